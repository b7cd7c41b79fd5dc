# The GPS trainers (linear-Gaussian controllers; the CNN policy by BADMM), evaluators, run outputs
# and configs.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
add_library(gpsplace_train STATIC
  ../config/yaml_section.cpp
  badmm_cost.cpp
  badmm_dual.cpp
  badmm_policy_linearisation.cpp
  policy_jacobian_linearisation.cpp
  badmm_sampling.cpp
  badmm_trainer.cpp
  cnn_blob.cpp
  cnn_evaluate.cpp
  cnn_rollout.cpp
  cnn_run_directory.cpp
  cnn_train_config.cpp
  controller_export.cpp
  evaluate.cpp
  iteration_dump.cpp
  perturbed_states.cpp
  policy_step_dump.cpp
  shifted_states.cpp
  lg_trainer.cpp
  rollout.cpp
  target_position_images.cpp
  run_directory.cpp
  train_config.cpp
)
target_include_directories(gpsplace_train PUBLIC ${PROJECT_SOURCE_DIR}/host)
target_compile_options(gpsplace_train PRIVATE -Wall -Wextra)
target_link_libraries(gpsplace_train PUBLIC gpsplace_gps gpsplace_io gpsplace_sim gpsplace_blob_writer gpsplace_runtime gpsplace_cnn
  yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
