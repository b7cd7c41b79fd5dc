# HIL tests: the link codec and its fuzz loop, the controller application core, and HIL
# episodes against the host runtime and the Cortex-M4F image under QEMU.
add_executable(hil_unit_tests
  test_link_codec.cpp
  test_link_fuzz.cpp
  test_controller_app.cpp
  ${PROJECT_SOURCE_DIR}/tests/runtime/portable/fixtures.cpp
)
target_include_directories(hil_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/runtime)
target_compile_options(hil_unit_tests PRIVATE -Wall -Wextra -ffp-contract=off)
target_link_libraries(hil_unit_tests PRIVATE gpsplace_app GTest::gtest_main)
gtest_discover_tests(hil_unit_tests TEST_PREFIX "hil." DISCOVERY_TIMEOUT 30)

add_executable(hil_episode_tests test_hil_episode.cpp)
target_compile_options(hil_episode_tests PRIVATE -Wall -Wextra)
target_include_directories(hil_episode_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hil_episode_tests PRIVATE gpsplace_hil GTest::gtest_main)
target_compile_definitions(hil_episode_tests PRIVATE GPSPLACE_CLI="$<TARGET_FILE:gpsplace>")
add_dependencies(hil_episode_tests gpsplace gpsplace_fw_host)
# One process for all episode tests: the tiny controller is trained once per process.
add_test(NAME hil.episodes COMMAND hil_episode_tests)
set_tests_properties(hil.episodes PROPERTIES TIMEOUT 300)

if(GPSPLACE_FIRMWARE_FOUND)
  find_program(GPSPLACE_ARM_NM arm-none-eabi-nm)
  foreach(image gpsplace_hil gpsplace_hil_poll)
    add_test(NAME hil.target.no_heap.${image}
      COMMAND ${CMAKE_COMMAND} -DNM=${GPSPLACE_ARM_NM} -DIMAGE=${GPSPLACE_FIRMWARE_IMAGE_DIR}/${image}.elf
              -P ${PROJECT_SOURCE_DIR}/tests/runtime/check_no_heap.cmake)
    # Label "target": nm over a Cortex-M4F image, no host code, so the sanitizer run
    # (tests/sanitize.sh, ctest -LE target) leaves it to the release ctest. hil.episodes, which
    # drives the QEMU image from the instrumented harness, stays in it.
    set_tests_properties(hil.target.no_heap.${image} PROPERTIES LABELS target)
  endforeach()
endif()
