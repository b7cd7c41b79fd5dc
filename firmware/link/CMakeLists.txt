# The controller link codec (include/gpsplace/link.hpp): framing, incremental decoder, typed
# messages. Allocation-free; built for the host and for the Cortex-M4F.
add_library(gpsplace_link STATIC link_frame.cpp link_messages.cpp)
target_include_directories(gpsplace_link PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_features(gpsplace_link PUBLIC cxx_std_17)
target_compile_options(gpsplace_link PRIVATE ${GPSPLACE_RUNTIME_FLAGS})
target_link_libraries(gpsplace_link PUBLIC gpsplace_runtime)
