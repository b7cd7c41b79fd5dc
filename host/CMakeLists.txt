# Host side: GPS trainer, exporter, evaluator, HIL harness and the `gpsplace` CLI.
add_compile_options(${GPSPLACE_HOST_SANITIZE_OPTIONS})  # empty unless GPSPLACE_SANITIZE (root CMakeLists.txt)
add_subdirectory(io)
add_subdirectory(gps)
add_subdirectory(cnn)
add_subdirectory(blob)
add_subdirectory(train)
add_subdirectory(hil)
add_subdirectory(reproduce)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Subcommands live in host/cli/cmd_<name>.cpp, one per file; each adds itself to this list.
set(GPSPLACE_CLI_SOURCES
  cli/main.cpp
  cli/cmd_train.cpp
  cli/cmd_eval.cpp
  cli/cmd_reproduce.cpp
  cli/cmd_inspect.cpp
  cli/cmd_demo.cpp
  cli/cmd_sim.cpp
  cli/cmd_render.cpp
  cli/cmd_hil.cpp
)
add_executable(gpsplace ${GPSPLACE_CLI_SOURCES})
target_compile_options(gpsplace PRIVATE -Wall -Wextra)
target_link_libraries(gpsplace PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json gpsplace_train gpsplace_target_runner)
target_include_directories(gpsplace PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gpsplace PRIVATE gpsplace_sim)
target_link_libraries(gpsplace PRIVATE gpsplace_hil)
set_target_properties(gpsplace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(gpsplace PRIVATE gpsplace_reproduce)
target_compile_definitions(gpsplace PRIVATE GPSPLACE_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/configs")
