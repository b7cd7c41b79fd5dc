# The hardware-in-the-loop harness: the simulated arm against the controller firmware running
# as a host process (gpsplace_fw_host) or on the Cortex-M4F under QEMU (gpsplace_hil.elf).
find_package(nlohmann_json REQUIRED)
add_library(gpsplace_hil STATIC fault_plan.cpp hil_episode.cpp link_peer.cpp runtime_process.cpp)
target_include_directories(gpsplace_hil PUBLIC ${PROJECT_SOURCE_DIR}/host PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(gpsplace_hil PRIVATE -Wall -Wextra)
target_compile_definitions(gpsplace_hil PRIVATE GPSPLACE_FW_HOST_PATH="$<TARGET_FILE:gpsplace_fw_host>")
target_link_libraries(gpsplace_hil PUBLIC gpsplace_link gpsplace_train gpsplace_target_runner
  nlohmann_json::nlohmann_json)
# The harness runs these: build them with it.
add_dependencies(gpsplace_hil gpsplace_fw_host)
if(TARGET gpsplace_firmware)
  add_dependencies(gpsplace_hil gpsplace_firmware)
endif()
