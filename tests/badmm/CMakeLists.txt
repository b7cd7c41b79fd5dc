# BADMM guided policy search with the CNN policy: ε-greedy sampling, BADMM terms, a short
# training run end to end through the CLI, NaN handling, camera/network size checks.
add_compile_options(${GPSPLACE_HOST_SANITIZE_OPTIONS})  # empty unless GPSPLACE_SANITIZE (root CMakeLists.txt)
add_executable(test_badmm
  test_badmm_sampling.cpp
  test_badmm_terms.cpp
  test_cnn_training_run.cpp
  test_perturbed_states.cpp
  test_shifted_states.cpp
  test_policy_jacobian_linearisation.cpp
  test_target_position_images.cpp
)
target_link_libraries(test_badmm PRIVATE gpsplace_train GTest::gtest_main)
target_compile_options(test_badmm PRIVATE -Wall -Wextra)
target_compile_definitions(test_badmm PRIVATE
  GPSPLACE_CLI="$<TARGET_FILE:gpsplace>"
  GPSPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_badmm gpsplace)
gtest_discover_tests(test_badmm DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Offline study of the policy step on a `gpsplace train --dump` directory (experiments/README.md).
find_package(CLI11 REQUIRED)
add_executable(gpsplace_policy_holdout experiments/policy_holdout.cpp)
target_link_libraries(gpsplace_policy_holdout PRIVATE gpsplace_train CLI11::CLI11)
target_compile_options(gpsplace_policy_holdout PRIVATE -Wall -Wextra)
add_dependencies(test_badmm gpsplace_policy_holdout)
add_executable(gpsplace_interpolation_floor experiments/interpolation_floor.cpp)
target_link_libraries(gpsplace_interpolation_floor PRIVATE gpsplace_train CLI11::CLI11)
target_compile_options(gpsplace_interpolation_floor PRIVATE -Wall -Wextra)
add_dependencies(test_badmm gpsplace_interpolation_floor)
target_compile_definitions(test_badmm PRIVATE
  GPSPLACE_INTERPOLATION_FLOOR="$<TARGET_FILE:gpsplace_interpolation_floor>")
target_compile_definitions(test_badmm PRIVATE GPSPLACE_POLICY_HOLDOUT="$<TARGET_FILE:gpsplace_policy_holdout>")
