# Runtime tests: the portable suite (host + Cortex-M4F in QEMU), host-only tests, benchmarks.
file(GLOB portable_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/portable/*.cpp)

add_executable(runtime_tests
  test_portable.cpp
  ${portable_sources}
)
target_include_directories(runtime_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(runtime_tests PRIVATE -Wall -Wextra -ffp-contract=off)
target_link_libraries(runtime_tests PRIVATE gpsplace_runtime GTest::gtest_main)
gtest_discover_tests(runtime_tests TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 30)
