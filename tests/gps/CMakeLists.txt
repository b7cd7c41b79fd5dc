# Tests and benchmarks of the guided-policy-search mathematics (host/gps) and host/io.
add_compile_options(${GPSPLACE_HOST_SANITIZE_OPTIONS})  # empty unless GPSPLACE_SANITIZE (root CMakeLists.txt)
add_executable(gps_tests
  test_gmm.cpp
  test_dynamics_fit.cpp
  test_cost_placement.cpp
  test_lqg.cpp
  test_traj_opt_kl.cpp
  test_init_controller.cpp
  test_npy.cpp
  test_gps_iteration.cpp
)
target_compile_options(gps_tests PRIVATE -Wall -Wextra)
target_link_libraries(gps_tests PRIVATE gpsplace_gps gpsplace_io GTest::gtest_main)
gtest_discover_tests(gps_tests TEST_PREFIX "gps." DISCOVERY_TIMEOUT 60)

find_package(benchmark QUIET)
# Benchmarks measure time: not built in the sanitizer tree, where nothing runs them.
if(benchmark_FOUND AND NOT GPSPLACE_SANITIZE)
  add_executable(bench_gps bench_gps.cpp)
  target_compile_options(bench_gps PRIVATE -Wall -Wextra)
  target_link_libraries(bench_gps PRIVATE gpsplace_gps benchmark::benchmark)
endif()
