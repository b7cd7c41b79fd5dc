# Hostile input: crafted bad blobs (every rejection with its own status, field and byte; each
# loaded from an exact-size buffer, so the sanitizer build catches any out-of-bounds read), the
# fuzz regression inputs replayed through the harnesses, and the bad-input contract of every
# entry point (CLI arguments, YAML configs, URDF files, blobs, sensor values, link frames,
# interrupted training).
add_executable(test_badinput test_bad_blobs.cpp test_bad_cnn_blobs.cpp test_fuzz_regressions.cpp
  test_sensor_contract.cpp
  ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_blob_loader.cpp
  ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_loop_sensor.cpp)
set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_blob_loader.cpp PROPERTIES
  COMPILE_DEFINITIONS "GPSPLACE_FUZZ_REPLAY;LLVMFuzzerTestOneInput=replay_blob_loader")
set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_loop_sensor.cpp PROPERTIES
  COMPILE_DEFINITIONS "GPSPLACE_FUZZ_REPLAY;LLVMFuzzerTestOneInput=replay_loop_sensor")
target_include_directories(test_badinput PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
target_compile_options(test_badinput PRIVATE -Wall -Wextra)
target_compile_definitions(test_badinput PRIVATE GPSPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(test_badinput PRIVATE gpsplace_blob_writer gpsplace_cnn_export GTest::gtest_main)
if(TARGET gpsplace_link)
  target_sources(test_badinput PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_link_decoder.cpp)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_link_decoder.cpp PROPERTIES
    COMPILE_DEFINITIONS "GPSPLACE_FUZZ_REPLAY;LLVMFuzzerTestOneInput=replay_link_decoder")
  target_compile_definitions(test_badinput PRIVATE GPSPLACE_HAVE_LINK)
  target_link_libraries(test_badinput PRIVATE gpsplace_link)
endif()
if(TARGET gpsplace_app)
  target_sources(test_badinput PRIVATE test_link_contract.cpp)
  target_link_libraries(test_badinput PRIVATE gpsplace_app)
endif()
gtest_discover_tests(test_badinput TEST_PREFIX "badinput." DISCOVERY_TIMEOUT 60)

# The bad-input contract of the `gpsplace` CLI (runs the program).
find_package(nlohmann_json REQUIRED)
add_executable(test_badinput_cli test_cli_contract.cpp)
target_include_directories(test_badinput_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
target_compile_options(test_badinput_cli PRIVATE -Wall -Wextra)
target_compile_definitions(test_badinput_cli PRIVATE
  GPSPLACE_CLI="$<TARGET_FILE:gpsplace>" GPSPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(test_badinput_cli PRIVATE gpsplace_blob_writer gpsplace_cnn_export
  nlohmann_json::nlohmann_json GTest::gtest_main)
add_dependencies(test_badinput_cli gpsplace)
gtest_discover_tests(test_badinput_cli TEST_PREFIX "badinput." DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 900)
