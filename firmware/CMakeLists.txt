# Runtime library (allocation-free C++17) and, when cross-compiling, the target images.
#
# Host build: builds gpsplace_runtime for the host and, when arm-none-eabi-gcc is installed,
# builds this same source tree again with toolchain/arm-none-eabi-cortex-m4f.cmake as an external
# project in ${CMAKE_BINARY_DIR}/firmware/arm (its images in .../firmware/arm/bin), on every
# build. GPSPLACE_FIRMWARE_IMAGE_DIR (cache) names that directory for tests and tools;
# GPSPLACE_FIRMWARE_FOUND says whether it exists.
set(GPSPLACE_RUNTIME_SOURCES
  runtime/arena.cpp
  runtime/blob_encoder.cpp
  runtime/blob_loader.cpp
  runtime/cnn_step.cpp
  runtime/crc32.cpp
  runtime/loop.cpp
  runtime/replay.cpp
  runtime/rng.cpp
  runtime/state.cpp
  runtime/status.cpp
  runtime/tvlg.cpp
)
# The blob loader validates the CNN sections with the CNN runtime's validators.
add_subdirectory(cnn)
add_library(gpsplace_runtime STATIC ${GPSPLACE_RUNTIME_SOURCES})
target_include_directories(gpsplace_runtime PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(gpsplace_runtime PUBLIC gpsplace_cnn_runtime)
target_compile_features(gpsplace_runtime PUBLIC cxx_std_17)
# Float views over blob bytes: keep the compiler from reasoning about types of that memory.
# Short loops stay loops: newlib-nano's memset/memcpy copy byte by byte, which costs more than
# the 6-float copies of the executor's hot path.
target_compile_options(gpsplace_runtime PRIVATE ${GPSPLACE_RUNTIME_FLAGS} -fno-strict-aliasing
  -fno-tree-loop-distribute-patterns)

# The controller link codec and the controller application, for the host and the target.
add_subdirectory(link)
add_subdirectory(app)

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(targets/mps2-an386)
  return()
endif()

# The controller firmware as a host process (HIL with --runtime host).
add_subdirectory(targets/host)

find_program(GPSPLACE_ARM_GCC arm-none-eabi-gcc)
set(GPSPLACE_FIRMWARE_BINARY_DIR ${CMAKE_BINARY_DIR}/firmware/arm)
set(GPSPLACE_FIRMWARE_IMAGE_DIR ${GPSPLACE_FIRMWARE_BINARY_DIR}/bin CACHE INTERNAL
    "Cortex-M4F images built by the firmware external project")
if(GPSPLACE_ARM_GCC)
  set(GPSPLACE_FIRMWARE_FOUND ON CACHE INTERNAL "arm-none-eabi toolchain found")
  include(ExternalProject)
  ExternalProject_Add(gpsplace_firmware
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${GPSPLACE_FIRMWARE_BINARY_DIR}
    CMAKE_ARGS
      -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/toolchain/arm-none-eabi-cortex-m4f.cmake
      -DCMAKE_BUILD_TYPE=Release
    BUILD_ALWAYS TRUE
    INSTALL_COMMAND ""
    BUILD_BYPRODUCTS
      ${GPSPLACE_FIRMWARE_IMAGE_DIR}/gpsplace_target_tests.elf
      ${GPSPLACE_FIRMWARE_IMAGE_DIR}/gpsplace_replay.elf
      ${GPSPLACE_FIRMWARE_IMAGE_DIR}/gpsplace_bench.elf
      ${GPSPLACE_FIRMWARE_IMAGE_DIR}/gpsplace_hil.elf
      ${GPSPLACE_FIRMWARE_IMAGE_DIR}/gpsplace_hil_poll.elf
  )
else()
  set(GPSPLACE_FIRMWARE_FOUND OFF CACHE INTERNAL "arm-none-eabi toolchain found")
  message(STATUS "arm-none-eabi-gcc not found: the Cortex-M4F images and their tests are skipped")
endif()
