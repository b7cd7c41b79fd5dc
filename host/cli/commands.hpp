#pragma once
// The `gpsplace` subcommands. Each takes the arguments after its own name (argv[0] is the
// subcommand name) and returns the process exit code: 0 success, 1 the operation failed
// (message on stderr), 2 bad usage or bad input.
namespace gpsplace::cli {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
};

}  // namespace gpsplace::cli
