# The controller application (one source for every target): the link in front of the target
# loop, and the main loop over a target's Platform (bytes in/out, clocks).
add_library(gpsplace_app STATIC controller_app.cpp main_loop.cpp)
target_include_directories(gpsplace_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(gpsplace_app PRIVATE ${GPSPLACE_RUNTIME_FLAGS} -fno-strict-aliasing)
target_link_libraries(gpsplace_app PUBLIC gpsplace_link gpsplace_runtime)
