# Fuzz build (a project of its own; run_fuzzers.sh configures it into build/fuzz with clang):
# libFuzzer harnesses over every parser of untrusted bytes, built with
# -fsanitize=fuzzer,address,undefined. The runtime, CNN runtime and link codec sources are
# compiled here again with coverage and sanitizers; the seed generator uses the host blob
# writer and CNN exporter (plain C++, no libtorch).
cmake_minimum_required(VERSION 3.20)
project(gpsplace_fuzz LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz build needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
set(RUNTIME_FLAGS -Wall -Wextra -ffp-contract=off -fno-strict-aliasing -fno-exceptions -fno-rtti)

# Code under test: instrumented for coverage (fuzzer-no-link) and sanitizers.
file(GLOB runtime_sources CONFIGURE_DEPENDS ${ROOT}/firmware/runtime/*.cpp ${ROOT}/firmware/cnn/*.cpp)
set(GPSPLACE_FUZZ_LINK OFF)
if(EXISTS ${ROOT}/include/gpsplace/link.hpp AND EXISTS ${ROOT}/firmware/link/link_frame.cpp)
  set(GPSPLACE_FUZZ_LINK ON)
  file(GLOB link_sources CONFIGURE_DEPENDS ${ROOT}/firmware/link/*.cpp)
  list(APPEND runtime_sources ${link_sources})
endif()
add_library(fuzz_runtime STATIC ${runtime_sources})
target_include_directories(fuzz_runtime PUBLIC ${ROOT}/include)
target_compile_options(fuzz_runtime PRIVATE ${RUNTIME_FLAGS} -fsanitize=fuzzer-no-link PUBLIC ${SANITIZERS})
target_link_options(fuzz_runtime PUBLIC -fsanitize=address,undefined)

# Host writers (seed generation, fixtures): sanitized, not coverage-instrumented.
add_library(fuzz_host STATIC
  ${ROOT}/host/blob/blob_writer.cpp
  ${ROOT}/host/blob/demo_vectors.cpp
  ${ROOT}/host/cnn/observation_normalisation.cpp
  ${ROOT}/host/cnn/cnn_float_reference.cpp
  ${ROOT}/host/cnn/cnn_quantise.cpp
  ${ROOT}/host/cnn/cnn_int8_reference.cpp
  ${ROOT}/host/cnn/cnn_export.cpp
)
target_include_directories(fuzz_host PUBLIC ${ROOT}/host/blob ${ROOT}/host ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fuzz_host PRIVATE -Wall -Wextra -ffp-contract=off)
target_link_libraries(fuzz_host PUBLIC fuzz_runtime)

add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE fuzz_host)

set(harnesses fuzz_blob_loader fuzz_loop_sensor)
if(GPSPLACE_FUZZ_LINK)
  list(APPEND harnesses fuzz_link_decoder)
  target_compile_definitions(make_seeds PRIVATE GPSPLACE_FUZZ_LINK)
else()
  message(STATUS "include/gpsplace/link.hpp or firmware/link/ missing: no link decoder harness")
endif()
foreach(h ${harnesses})
  add_executable(${h} ${h}.cpp)
  target_compile_options(${h} PRIVATE -Wall -Wextra -fsanitize=fuzzer)
  target_link_options(${h} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${h} PRIVATE fuzz_host)
endforeach()
# The list of harnesses for run_fuzzers.sh.
string(REPLACE ";" "\n" harness_lines "${harnesses}")
file(WRITE ${CMAKE_BINARY_DIR}/harnesses.txt "${harness_lines}\n")
