# Runtime tests: the portable suite on the host and on the Cortex-M4F in QEMU, host-only tests
# (writer, loader fuzz, zero allocation, host-vs-target bit identity), benchmarks.
file(GLOB portable_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/portable/*.cpp)

add_executable(runtime_tests test_portable.cpp ${portable_sources})
# The portable suites keep their fixtures in file-scope statics (the target image has no heap),
# so each file stays its own translation unit.
set_target_properties(runtime_tests PROPERTIES UNITY_BUILD OFF)
target_include_directories(runtime_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(runtime_tests PRIVATE -Wall -Wextra -ffp-contract=off)
target_link_libraries(runtime_tests PRIVATE gpsplace_runtime GTest::gtest_main)
gtest_discover_tests(runtime_tests TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 30)

set(host_test_sources test_blob_writer.cpp test_fuzz_loader.cpp)
if(GPSPLACE_FIRMWARE_FOUND)
  list(APPEND host_test_sources test_target_qemu.cpp)
endif()
add_executable(runtime_host_tests ${host_test_sources})
target_include_directories(runtime_host_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(runtime_host_tests PRIVATE -Wall -Wextra)
target_link_libraries(runtime_host_tests PRIVATE gpsplace_target_runner GTest::gtest_main)
gtest_discover_tests(runtime_host_tests TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120)

# Its own binary: it replaces malloc for the whole process.
add_executable(runtime_alloc_tests test_no_allocation.cpp)
target_compile_options(runtime_alloc_tests PRIVATE -Wall -Wextra)
target_link_libraries(runtime_alloc_tests PRIVATE gpsplace_target_runner GTest::gtest_main)
gtest_discover_tests(runtime_alloc_tests TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 30)

find_package(benchmark QUIET)
# Benchmarks measure time: not built in the sanitizer tree, where nothing runs them.
if(benchmark_FOUND AND NOT GPSPLACE_SANITIZE)
  add_executable(bench_runtime bench_runtime.cpp portable/fixtures.cpp)
  target_include_directories(bench_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(bench_runtime PRIVATE -Wall -Wextra -ffp-contract=off)
  target_link_libraries(bench_runtime PRIVATE gpsplace_runtime benchmark::benchmark_main)
endif()

if(GPSPLACE_FIRMWARE_FOUND)
  find_program(GPSPLACE_QEMU_SYSTEM_ARM qemu-system-arm)
  find_program(GPSPLACE_ARM_NM arm-none-eabi-nm)
  find_program(GPSPLACE_ARM_GXX arm-none-eabi-g++)
  set(images ${GPSPLACE_FIRMWARE_IMAGE_DIR})
  add_dependencies(runtime_host_tests gpsplace_firmware)
  # Label "target" on the tests below: all their work is in the uninstrumented Cortex-M4F images
  # (run in QEMU, read with nm) or the arm-none-eabi toolchain, none in host code, so the
  # sanitizer run (tests/sanitize.sh, ctest -LE target) leaves them to the release ctest. The
  # host-vs-target tests of runtime_host_tests run host code and stay in it.
  if(GPSPLACE_QEMU_SYSTEM_ARM)
    add_test(NAME runtime.target.portable_suite
      COMMAND ${GPSPLACE_QEMU_SYSTEM_ARM} -machine mps2-an386 -nographic -monitor none -serial none
              -semihosting-config enable=on,target=native -kernel ${images}/gpsplace_target_tests.elf)
    set_tests_properties(runtime.target.portable_suite PROPERTIES TIMEOUT 120 LABELS target
      PASS_REGULAR_EXPRESSION "ALL PASSED" FAIL_REGULAR_EXPRESSION "FAIL|FAULT")
  endif()
  foreach(image gpsplace_target_tests gpsplace_replay gpsplace_bench)
    add_test(NAME runtime.target.no_heap.${image}
      COMMAND ${CMAKE_COMMAND} -DNM=${GPSPLACE_ARM_NM} -DIMAGE=${images}/${image}.elf
              -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_heap.cmake)
    set_tests_properties(runtime.target.no_heap.${image} PROPERTIES LABELS target)
  endforeach()
  add_test(NAME runtime.target.malloc_does_not_link
    COMMAND ${CMAKE_COMMAND} -DCXX=${GPSPLACE_ARM_GXX}
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/target/uses_malloc.cpp
            -DLINKER_SCRIPT=${PROJECT_SOURCE_DIR}/firmware/targets/mps2-an386/mps2-an386.ld
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/uses_malloc.elf
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_malloc_link_fails.cmake)
  set_tests_properties(runtime.target.malloc_does_not_link PROPERTIES LABELS target)
  # Not a test: prints instruction counts per TVLG step on the target and the image sizes.
  add_custom_target(runtime_target_report
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/target/report.sh ${images}
    DEPENDS gpsplace_firmware USES_TERMINAL)
endif()
