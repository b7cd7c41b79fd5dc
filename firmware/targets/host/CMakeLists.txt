# gpsplace_fw_host: the controller firmware (firmware/app) as a host process, the link on its
# stdin/stdout. Used by `gpsplace hil --runtime host` and the HIL tests.
add_executable(gpsplace_fw_host fw_host_main.cpp posix_platform.cpp)
target_include_directories(gpsplace_fw_host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(gpsplace_fw_host PRIVATE ${GPSPLACE_RUNTIME_FLAGS})
target_link_libraries(gpsplace_fw_host PRIVATE gpsplace_app)
set_target_properties(gpsplace_fw_host PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
