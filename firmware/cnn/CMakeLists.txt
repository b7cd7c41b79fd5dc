# CNN policy runtime: section validation, arena sizing, float32 and int8 kernels, inference.
# Allocation-free C++17 with the runtime flags; depends on nothing but the compiler.
#
# Int8 kernels: one of two implementations of cnn_kernels.hpp's int8 functions is compiled —
# the Cortex-M4 DSP-extension kernels (cnn_kernels_s8_dsp.cpp) where the compiler targets
# __ARM_FEATURE_DSP, else the portable C reference (cnn_kernels_s8.cpp). GPSPLACE_CNN_S8_KERNELS
# (auto | portable | dsp) overrides the choice, e.g. to measure the portable kernels on the target.
set(GPSPLACE_CNN_S8_KERNELS auto CACHE STRING "int8 CNN kernels: auto, portable or dsp")
set_property(CACHE GPSPLACE_CNN_S8_KERNELS PROPERTY STRINGS auto portable dsp)
include(CheckCXXSourceCompiles)
check_cxx_source_compiles([=[
#if !defined(__ARM_FEATURE_DSP) || !defined(__ARM_FEATURE_SIMD32)
#error no DSP extension
#endif
int main() { return 0; }
]=] GPSPLACE_CNN_HAVE_ARM_DSP)
if(GPSPLACE_CNN_S8_KERNELS STREQUAL "dsp" OR
   (GPSPLACE_CNN_S8_KERNELS STREQUAL "auto" AND GPSPLACE_CNN_HAVE_ARM_DSP))
  set(cnn_s8_kernels cnn_kernels_s8_dsp.cpp)
else()
  set(cnn_s8_kernels cnn_kernels_s8.cpp)
endif()
message(STATUS "gpsplace: int8 CNN kernels ${cnn_s8_kernels}")

# The DSP kernels (GCC): short copy and zero loops stay loops (newlib-nano's memcpy / memset copy
# byte by byte), and no pre-register-allocation scheduling, which raises register pressure
# around the asm blocks and costs 7 % more instructions (measured with gpsplace_cnn_bench).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(cnn_kernels_s8_dsp.cpp PROPERTIES
                              COMPILE_OPTIONS "-fno-tree-loop-distribute-patterns;-fno-schedule-insns")
endif()

add_library(gpsplace_cnn_runtime STATIC
  cnn_status.cpp
  cnn_section_validate.cpp
  cnn_normalisation_validate.cpp
  cnn_prepare.cpp
  cnn_kernels_f32.cpp
  cnn_kernels_s8_common.cpp
  ${cnn_s8_kernels}
  cnn_kernels_s16.cpp
  cnn_infer.cpp
)
target_include_directories(gpsplace_cnn_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
target_compile_options(gpsplace_cnn_runtime PRIVATE ${GPSPLACE_RUNTIME_FLAGS})

# Host build: the DSP kernels over the C model of the DSP instructions (cnn_dsp_intrinsics.hpp),
# so that the shared kernel tests (tests/cnn) and the sanitizers also run the DSP source.
if(NOT CMAKE_CROSSCOMPILING)
  add_library(gpsplace_cnn_kernels_s8_dsp_model STATIC cnn_kernels_s8_common.cpp
              cnn_kernels_s8_dsp.cpp)
  target_include_directories(gpsplace_cnn_kernels_s8_dsp_model PUBLIC
                             ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
  target_compile_options(gpsplace_cnn_kernels_s8_dsp_model PRIVATE ${GPSPLACE_RUNTIME_FLAGS})
endif()
