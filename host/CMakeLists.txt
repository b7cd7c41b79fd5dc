# Host side: GPS trainer, exporter, evaluator, HIL harness and the `gpsplace` CLI.
add_subdirectory(io)
add_subdirectory(gps)
add_subdirectory(cnn)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Subcommands live in host/cli/cmd_<name>.cpp, one per file; each adds itself to this list.
set(GPSPLACE_CLI_SOURCES
  cli/main.cpp
)
add_executable(gpsplace ${GPSPLACE_CLI_SOURCES})
target_compile_options(gpsplace PRIVATE -Wall -Wextra)
target_link_libraries(gpsplace PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(gpsplace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
