#pragma once
// Runs `gpsplace` subcommands as child processes, at most `jobs` at a time. Each training run
// is its own process, so runs overlap fully (the simulator serialises physics steps within one
// process; see README "Design notes").
#include <string>
#include <vector>

namespace gpsplace::host {

struct ChildJob {
  std::vector<std::string> args;  // after the program name, e.g. {"train", "--config", ...}
  std::string stdout_path;        // the child's stdout and stderr go here
  int exit_code = -1;
};

// Runs every job (program = this executable); returns when all have finished.
void run_jobs(const std::string& program, std::vector<ChildJob>& jobs, int max_parallel);

// Path of the running executable (/proc/self/exe).
std::string self_executable();

}  // namespace gpsplace::host
