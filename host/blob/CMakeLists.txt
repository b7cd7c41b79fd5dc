# Host-side blob tools: the writer/reader used by the trainer and the CLI, and the runner that
# executes the Cortex-M4F images under QEMU with demo inputs.
add_library(gpsplace_blob_writer STATIC blob_writer.cpp)
target_include_directories(gpsplace_blob_writer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(gpsplace_blob_writer PRIVATE -Wall -Wextra)
target_link_libraries(gpsplace_blob_writer PUBLIC gpsplace_runtime)

add_library(gpsplace_target_runner STATIC qemu_runner.cpp demo_vectors.cpp)
target_include_directories(gpsplace_target_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(gpsplace_target_runner PRIVATE -Wall -Wextra)
target_compile_definitions(gpsplace_target_runner PRIVATE
  GPSPLACE_FIRMWARE_IMAGE_DIR="${GPSPLACE_FIRMWARE_IMAGE_DIR}")
target_link_libraries(gpsplace_target_runner PUBLIC gpsplace_blob_writer)
