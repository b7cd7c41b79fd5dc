# CNN policy on the host: the libtorch network and its training step (the only libtorch code
# of the project: policy_net.cpp, policy_trainer.cpp and quantisation_aware_tuning.cpp), float
# and integer references, post-training quantisation, section export and description.
find_package(Torch REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

# The runtime kernels are built here unless the firmware tree already defines them.
if(NOT TARGET gpsplace_cnn_runtime)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../../firmware/cnn
                   ${CMAKE_BINARY_DIR}/firmware/cnn)
endif()

# Plain C++ part (no libtorch): fast to compile, usable by every host tool.
add_library(gpsplace_cnn_export STATIC
  observation_normalisation.cpp
  cnn_float_reference.cpp
  cnn_quantise.cpp
  cnn_int8_reference.cpp
  cnn_export.cpp
  cnn_describe.cpp
  linear_skip_fold.cpp
  target_estimate_fold.cpp
  int8_action_error.cpp
  cnn_weight_average.cpp
)
target_include_directories(gpsplace_cnn_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(gpsplace_cnn_export PUBLIC gpsplace_cnn_runtime
                      PRIVATE nlohmann_json::nlohmann_json)
# The integer reference must round floats exactly as the runtime does: no FMA contraction.
target_compile_options(gpsplace_cnn_export PRIVATE -Wall -Wextra -ffp-contract=off)

# libtorch part.
add_library(gpsplace_cnn STATIC
  policy_net.cpp
  policy_trainer.cpp
  quantisation_aware_tuning.cpp
)
target_include_directories(gpsplace_cnn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(gpsplace_cnn PUBLIC gpsplace_cnn_export Eigen3::Eigen PRIVATE ${TORCH_LIBRARIES})
target_compile_options(gpsplace_cnn PRIVATE -Wall -Wextra)
