# Host trainer, evaluator and CLI tests.
add_executable(test_host
  test_controller_export.cpp
  test_train_config.cpp
  test_training_run.cpp
)
target_link_libraries(test_host PRIVATE gpsplace_train GTest::gtest_main)
target_compile_options(test_host PRIVATE -Wall -Wextra)
target_compile_definitions(test_host PRIVATE
  GPSPLACE_CLI="$<TARGET_FILE:gpsplace>"
  GPSPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_host gpsplace)
gtest_discover_tests(test_host DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
