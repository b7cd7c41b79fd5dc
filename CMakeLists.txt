# gpsplace — guided policy search for object placement, with an allocation-free runtime.
#
# Two CMake builds share this file:
#   * the host build (default): runtime library for the host, simulator, trainer, CLI, tests;
#     it also drives the firmware build below as an external project when the
#     arm-none-eabi toolchain is installed, so that ctest can run the target tests in QEMU.
#   * the firmware build: configured with toolchain/arm-none-eabi-cortex-m4f.cmake; only the
#     runtime and the firmware images for firmware/targets/<board>/.
cmake_minimum_required(VERSION 3.20)
project(gpsplace VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The runtime must produce the same float bits on every target: no FMA contraction anywhere.
set(GPSPLACE_RUNTIME_FLAGS -Wall -Wextra -Werror -ffp-contract=off -fno-exceptions -fno-rtti)

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(firmware)
  return()
endif()

option(GPSPLACE_SANITIZE "Build the host with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(GPSPLACE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # The host side's Eigen and libtorch code (host/, sim/ and the tests of the trainer, the GPS
  # maths, the simulator and the libtorch network) leaves out UBSan's null and alignment checks:
  # they instrument every pointer Eigen touches and are 40 % of that code's compile time under
  # the sanitizers (the first GPS batch: 64 s, 41 s without them), ASan still reports a null
  # dereference, and Eigen aligns its own storage. Everything that runs on the Cortex-M4F — the
  # runtime, the CNN kernels, the link codec, the controller application — and their tests keep
  # every check: there a misaligned multi-word access faults.
  set(GPSPLACE_HOST_SANITIZE_OPTIONS -fno-sanitize=null,alignment)
endif()

# Host targets compile their files in batches (CMake unity build): the Eigen, gtest and libtorch
# headers are parsed, and their common templates instantiated, once a batch instead of once a
# file. Six GPS files under the sanitizers: 34.5 s of compiler time alone, 18.6 s as one batch.
# Each file still builds on its own (OFF, e.g. for quick incremental rebuilds).
option(GPSPLACE_UNITY_BUILD "Compile each host target's files in batches" ON)
set(CMAKE_UNITY_BUILD ${GPSPLACE_UNITY_BUILD})

enable_testing()
add_subdirectory(firmware)
add_subdirectory(sim)
add_subdirectory(host)
add_subdirectory(tests)
