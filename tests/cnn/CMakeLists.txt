# CNN policy tests: kernels, section validation, arena, zero allocations (no libtorch), golden
# tests against libtorch and the integer reference, training, and the target-portable golden
# check (the vectors are generated into the build tree by cnn_golden_gen).
set(CNN_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(cnn_runtime_tests test_cnn_kernels.cpp test_cnn_section.cpp test_int8_action_error.cpp
               test_cnn_weight_average.cpp)
target_link_libraries(cnn_runtime_tests PRIVATE gpsplace_cnn_export GTest::gtest_main)
target_compile_options(cnn_runtime_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(cnn_runtime_tests PROPERTIES LABELS cnn)

# Its own binary: it replaces malloc and operator new.
add_executable(cnn_no_alloc_tests test_cnn_no_alloc.cpp)
target_link_libraries(cnn_no_alloc_tests PRIVATE gpsplace_cnn_export GTest::gtest_main)
target_compile_options(cnn_no_alloc_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(cnn_no_alloc_tests PROPERTIES LABELS cnn)

add_executable(cnn_torch_tests test_cnn_golden.cpp test_cnn_trainer.cpp test_linear_skip.cpp
               test_target_estimate_fold.cpp test_unread_robot_inputs.cpp
               test_quantisation_aware_tuning.cpp)
target_link_libraries(cnn_torch_tests PRIVATE gpsplace_cnn GTest::gtest_main)
target_compile_options(cnn_torch_tests PRIVATE -Wall -Wextra ${GPSPLACE_HOST_SANITIZE_OPTIONS})
gtest_discover_tests(cnn_torch_tests PROPERTIES LABELS cnn DISCOVERY_TIMEOUT 60)

# Golden vectors for every target: generated header in the build tree.
add_executable(cnn_golden_gen cnn_golden_gen.cpp)
target_link_libraries(cnn_golden_gen PRIVATE gpsplace_cnn)
target_compile_options(cnn_golden_gen PRIVATE -Wall -Wextra ${GPSPLACE_HOST_SANITIZE_OPTIONS})
set(CNN_GOLDEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(CNN_GOLDEN_HEADER ${CNN_GOLDEN_DIR}/cnn_golden_vectors.hpp)
add_custom_command(
  OUTPUT ${CNN_GOLDEN_HEADER}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CNN_GOLDEN_DIR}
  COMMAND cnn_golden_gen ${CNN_GOLDEN_HEADER}
  DEPENDS cnn_golden_gen
  COMMENT "Generating the CNN golden vectors")
add_custom_target(cnn_golden_vectors DEPENDS ${CNN_GOLDEN_HEADER})
set(GPSPLACE_CNN_GOLDEN_DIR ${CNN_GOLDEN_DIR} CACHE INTERNAL "Directory of cnn_golden_vectors.hpp")

# The target-portable check, compiled with the runtime flags, run on the host.
add_library(gpsplace_cnn_golden_check STATIC target/cnn_golden_check.cpp ${CNN_GOLDEN_HEADER})
target_include_directories(gpsplace_cnn_golden_check PUBLIC ${CNN_TEST_DIR}/target ${CNN_GOLDEN_DIR})
target_link_libraries(gpsplace_cnn_golden_check PUBLIC gpsplace_cnn_runtime)
target_compile_options(gpsplace_cnn_golden_check PRIVATE ${GPSPLACE_RUNTIME_FLAGS})
add_executable(cnn_golden_target_tests test_cnn_golden_target.cpp)
target_link_libraries(cnn_golden_target_tests PRIVATE gpsplace_cnn_golden_check GTest::gtest_main)
gtest_discover_tests(cnn_golden_target_tests PROPERTIES LABELS cnn)

# The target-portable int8 kernel check (odd sizes, extremes) against both kernel sets: the
# portable ones of the host runtime, and the DSP ones over the C model of the DSP instructions.
# The Cortex-M4F runs it in gpsplace_cnn_golden.elf (cnn.target.golden).
add_executable(cnn_kernel_check_tests test_cnn_kernel_check.cpp target/cnn_kernel_check.cpp)
target_include_directories(cnn_kernel_check_tests PRIVATE ${CNN_TEST_DIR}/target)
target_link_libraries(cnn_kernel_check_tests PRIVATE gpsplace_cnn_runtime GTest::gtest_main)
target_compile_options(cnn_kernel_check_tests PRIVATE ${GPSPLACE_RUNTIME_FLAGS})
gtest_discover_tests(cnn_kernel_check_tests PROPERTIES LABELS cnn TEST_PREFIX portable.)
add_executable(cnn_kernel_check_dsp_model_tests test_cnn_kernel_check.cpp
               target/cnn_kernel_check.cpp)
target_include_directories(cnn_kernel_check_dsp_model_tests PRIVATE ${CNN_TEST_DIR}/target)
target_link_libraries(cnn_kernel_check_dsp_model_tests PRIVATE gpsplace_cnn_kernels_s8_dsp_model
                      GTest::gtest_main)
target_compile_options(cnn_kernel_check_dsp_model_tests PRIVATE ${GPSPLACE_RUNTIME_FLAGS})
gtest_discover_tests(cnn_kernel_check_dsp_model_tests PROPERTIES LABELS cnn TEST_PREFIX dsp_model.)

find_package(benchmark QUIET)
# Benchmarks measure time: not built in the sanitizer tree, where nothing runs them.
if(benchmark_FOUND AND NOT GPSPLACE_SANITIZE)
  add_executable(bench_cnn bench_cnn.cpp)
  target_link_libraries(bench_cnn PRIVATE gpsplace_cnn benchmark::benchmark)
  target_compile_options(bench_cnn PRIVATE -Wall -Wextra)
endif()

# The same golden test on the Cortex-M4F under QEMU (image gpsplace_cnn_golden.elf, built by the
# firmware external project from the vectors generated above).
if(GPSPLACE_FIRMWARE_FOUND AND TARGET gpsplace_firmware)
  add_dependencies(gpsplace_firmware cnn_golden_vectors)
  find_program(GPSPLACE_QEMU_SYSTEM_ARM qemu-system-arm)
  if(GPSPLACE_QEMU_SYSTEM_ARM)
    add_test(NAME cnn.target.golden
      COMMAND ${GPSPLACE_QEMU_SYSTEM_ARM} -machine mps2-an386 -nographic -monitor none -serial none
              -semihosting-config enable=on,target=native
              -kernel ${GPSPLACE_FIRMWARE_IMAGE_DIR}/gpsplace_cnn_golden.elf)
    # Label "target": QEMU runs the uninstrumented image, no host code is involved, so the
    # sanitizer run (tests/sanitize.sh, ctest -LE target) leaves it to the release ctest; the
    # same vectors are checked on the host by cnn_golden_target_tests, which it does run.
    set_tests_properties(cnn.target.golden PROPERTIES TIMEOUT 300 LABELS "cnn;target"
      PASS_REGULAR_EXPRESSION "CNN GOLDEN PASSED" FAIL_REGULAR_EXPRESSION "CNN GOLDEN FAILED")
  endif()
  find_program(GPSPLACE_ARM_NM arm-none-eabi-nm)
  foreach(image gpsplace_cnn_golden gpsplace_cnn_bench)
    add_test(NAME cnn.target.no_heap.${image}
      COMMAND ${CMAKE_COMMAND} -DNM=${GPSPLACE_ARM_NM} -DIMAGE=${GPSPLACE_FIRMWARE_IMAGE_DIR}/${image}.elf
              -P ${PROJECT_SOURCE_DIR}/tests/runtime/check_no_heap.cmake)
    # Label "target": nm over a Cortex-M4F image, no host code (see above).
    set_tests_properties(cnn.target.no_heap.${image} PROPERTIES LABELS "cnn;target")
  endforeach()
endif()
