# CNN policy runtime: section validation, arena sizing, float32 and int8 kernels, inference.
# Allocation-free C++17 with the runtime flags; depends on nothing but the compiler.
add_library(gpsplace_cnn_runtime STATIC
  cnn_status.cpp
  cnn_section_validate.cpp
  cnn_normalisation_validate.cpp
  cnn_prepare.cpp
  cnn_kernels_f32.cpp
  cnn_kernels_s8.cpp
  cnn_infer.cpp
)
target_include_directories(gpsplace_cnn_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
target_compile_options(gpsplace_cnn_runtime PRIVATE ${GPSPLACE_RUNTIME_FLAGS})
