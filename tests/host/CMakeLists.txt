# Host trainer, evaluator and CLI tests.
add_compile_options(${GPSPLACE_HOST_SANITIZE_OPTIONS})  # empty unless GPSPLACE_SANITIZE (root CMakeLists.txt)
add_executable(test_host
  test_controller_export.cpp
  test_eval_report.cpp
  test_reproduce_plan.cpp
  test_train_config.cpp
  test_training_run.cpp
)
target_link_libraries(test_host PRIVATE gpsplace_train gpsplace_reproduce GTest::gtest_main)
target_compile_options(test_host PRIVATE -Wall -Wextra)
target_compile_definitions(test_host PRIVATE
  GPSPLACE_CLI="$<TARGET_FILE:gpsplace>"
  GPSPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_host gpsplace)
gtest_discover_tests(test_host DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The reduced reproduction protocol: the report, every table and figure, all numbers finite.
add_test(NAME host.reproduce_quick
  COMMAND ${CMAKE_COMMAND} -E env bash -c
    "rm -rf reproduce_quick && $<TARGET_FILE:gpsplace> reproduce --quick --jobs 2 --out reproduce_quick && python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_reproduce_report.py reproduce_quick table2,table3,table4,table5,table6,table7,fig3,fig4_samples_to_success,fig4_curves,fig9 fig3,fig4,fig9"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# The longest test by far: a high COST makes ctest start it first, also on a fresh tree without
# timing data. Label "reproduction": the sanitizer stage (tests/sanitize.sh) leaves it to the
# release ctest — its nine child training runs repeat trainer code that the trainer and CLI tests
# already run under the sanitizers, at 221 s of the stage's 889 s of test time.
set_tests_properties(host.reproduce_quick PROPERTIES TIMEOUT 1200 COST 10000 LABELS reproduction)
