# The GPS trainer for linear-Gaussian controllers, its evaluator, run outputs and configs.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
add_library(gpsplace_train STATIC
  ../config/yaml_section.cpp
  controller_export.cpp
  evaluate.cpp
  iteration_dump.cpp
  lg_trainer.cpp
  rollout.cpp
  run_directory.cpp
  train_config.cpp
)
target_include_directories(gpsplace_train PUBLIC ${PROJECT_SOURCE_DIR}/host)
target_compile_options(gpsplace_train PRIVATE -Wall -Wextra)
target_link_libraries(gpsplace_train PUBLIC gpsplace_gps gpsplace_io gpsplace_sim gpsplace_blob_writer gpsplace_runtime
  yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
