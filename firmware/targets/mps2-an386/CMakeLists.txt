# Images for QEMU's mps2-an386 (Cortex-M4F). Built only in the firmware (cross) build.
#   gpsplace_replay.elf        golden replay of a blob + replay input loaded by -device loader
#   gpsplace_target_tests.elf  the portable runtime test suite (tests/runtime/portable)
#   gpsplace_bench.elf         instruction counts per TVLG step (run with -icount shift=0)
#   gpsplace_hil.elf           the controller application on UART0 (HIL, `gpsplace hil`)
#   gpsplace_hil_poll.elf      the same, idling by polling (instruction counts under -icount)
set(board_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(tests_dir ${PROJECT_SOURCE_DIR}/tests/runtime)

add_library(gpsplace_board_mps2_an386 OBJECT startup.cpp semihosting.cpp console.cpp)
target_compile_options(gpsplace_board_mps2_an386 PRIVATE ${GPSPLACE_RUNTIME_FLAGS})
target_include_directories(gpsplace_board_mps2_an386 PUBLIC ${board_dir} ${PROJECT_SOURCE_DIR}/include)

function(gpsplace_add_image name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:gpsplace_board_mps2_an386>)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_include_directories(${name} PRIVATE ${board_dir})
  target_compile_options(${name} PRIVATE ${GPSPLACE_RUNTIME_FLAGS})
  target_link_libraries(${name} PRIVATE gpsplace_runtime)
  target_link_options(${name} PRIVATE -T${board_dir}/mps2-an386.ld -Wl,-Map=${CMAKE_BINARY_DIR}/bin/${name}.map)
  set_target_properties(${name} PROPERTIES LINK_DEPENDS ${board_dir}/mps2-an386.ld)
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${GPSPLACE_ARM_SIZE} $<TARGET_FILE:${name}> > ${CMAKE_BINARY_DIR}/bin/${name}.size.txt
    VERBATIM)
endfunction()

gpsplace_add_image(gpsplace_replay replay_main.cpp)

file(GLOB portable_sources CONFIGURE_DEPENDS ${tests_dir}/portable/*.cpp)
gpsplace_add_image(gpsplace_target_tests ${tests_dir}/target/test_main.cpp ${portable_sources})
target_include_directories(gpsplace_target_tests PRIVATE ${tests_dir})

gpsplace_add_image(gpsplace_bench ${tests_dir}/target/bench_main.cpp ${tests_dir}/portable/fixtures.cpp)
target_include_directories(gpsplace_bench PRIVATE ${tests_dir})

gpsplace_add_image(gpsplace_hil hil_main.cpp uart_cmsdk.cpp)
target_link_libraries(gpsplace_hil PRIVATE gpsplace_app)
# The same with a polling idle loop instead of WFI: for instruction counts under -icount.
gpsplace_add_image(gpsplace_hil_poll hil_main.cpp uart_cmsdk.cpp)
target_link_libraries(gpsplace_hil_poll PRIVATE gpsplace_app)
target_compile_definitions(gpsplace_hil_poll PRIVATE GPSPLACE_HIL_IDLE_POLL=1)

# gpsplace_cnn_golden.elf: the CNN golden test and the int8 kernel check, when the host build
# generated the golden vectors (tests/cnn: cnn_golden_vectors.hpp from libtorch and the host
# integer reference).
if(GPSPLACE_CNN_GOLDEN_DIR AND EXISTS ${GPSPLACE_CNN_GOLDEN_DIR}/cnn_golden_vectors.hpp)
  gpsplace_add_image(gpsplace_cnn_golden cnn_golden_main.cpp
    ${PROJECT_SOURCE_DIR}/tests/cnn/target/cnn_golden_check.cpp
    ${PROJECT_SOURCE_DIR}/tests/cnn/target/cnn_kernel_check.cpp)
  target_include_directories(gpsplace_cnn_golden PRIVATE ${PROJECT_SOURCE_DIR}/tests/cnn/target
    ${GPSPLACE_CNN_GOLDEN_DIR})
  # Instructions per CNN inference and per multiply-accumulate (run with -icount shift=0).
  gpsplace_add_image(gpsplace_cnn_bench cnn_bench_main.cpp)
  target_include_directories(gpsplace_cnn_bench PRIVATE ${GPSPLACE_CNN_GOLDEN_DIR})
endif()
