# Tests of the simulation: URDF loading, kinematics, ODE plant, tasks, camera, YAML config, CLI.
add_compile_options(${GPSPLACE_HOST_SANITIZE_OPTIONS})  # empty unless GPSPLACE_SANITIZE (root CMakeLists.txt)
add_executable(test_sim
  test_kinematics.cpp
  test_urdf_errors.cpp
  test_plant.cpp
  test_tasks.cpp
  test_renderer.cpp
  test_config_yaml.cpp
)
target_link_libraries(test_sim PRIVATE gpsplace_sim GTest::gtest_main)
target_compile_options(test_sim PRIVATE -Wall -Wextra)
# The CLI exit-code tests run the gpsplace program.
if(TARGET gpsplace)
  add_dependencies(test_sim gpsplace)
  target_compile_definitions(test_sim PRIVATE GPSPLACE_CLI_PATH="$<TARGET_FILE:gpsplace>")
else()
  target_compile_definitions(test_sim PRIVATE GPSPLACE_CLI_PATH="${CMAKE_BINARY_DIR}/bin/gpsplace")
endif()
gtest_discover_tests(test_sim DISCOVERY_TIMEOUT 60)

find_package(benchmark QUIET)
# Benchmarks measure time: not built in the sanitizer tree, where nothing runs them.
if(benchmark_FOUND AND NOT GPSPLACE_SANITIZE)
  add_executable(bench_sim bench_sim.cpp)
  target_link_libraries(bench_sim PRIVATE gpsplace_sim benchmark::benchmark)
  target_compile_options(bench_sim PRIVATE -Wall -Wextra)
endif()
