// `gpsplace` — one program, one subcommand per task (train, eval, inspect, sim, render, hil, ...).
#include <cstdio>
#include <cstring>

#include "commands.hpp"

namespace gpsplace::cli {
// Subcommands are declared here and defined in cmd_<name>.cpp.
int run_train(int argc, char** argv);
int run_eval(int argc, char** argv);
int run_reproduce(int argc, char** argv);
int run_inspect(int argc, char** argv);
int run_demo(int argc, char** argv);
int run_sim(int argc, char** argv);
int run_render(int argc, char** argv);
int run_hil(int argc, char** argv);
}  // namespace gpsplace::cli

namespace {

using gpsplace::cli::Command;

// Add a subcommand: declare its run function above and list it here.
constexpr Command kCommands[] = {
    {"version", "print the program and blob-format versions", nullptr},
    {"train", "train controllers by guided policy search from a config", gpsplace::cli::run_train},
    {"eval", "evaluate a blob's controllers on the simulated arm", gpsplace::cli::run_eval},
    {"reproduce", "run the paper's experiments and write a report beside its numbers", gpsplace::cli::run_reproduce},
    {"inspect", "print and validate a parameter blob", gpsplace::cli::run_inspect},
    {"demo", "run a demo blob on the host and in QEMU, compare bit for bit", gpsplace::cli::run_demo},
    {"sim", "simulator: forward kinematics (sim fk), real-time factor (sim bench)", gpsplace::cli::run_sim},
    {"render", "render a task scene's camera image to a PNG file", gpsplace::cli::run_render},
    {"hil", "one hardware-in-the-loop episode: simulated arm against the firmware (host or QEMU)", gpsplace::cli::run_hil},
};

void print_usage(std::FILE* out) {
  std::fprintf(out, "usage: gpsplace <command> [options]\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
  std::fprintf(out, "\nRun 'gpsplace <command> --help' for the options of one command.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    print_usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (std::strcmp(argv[1], "version") == 0 || std::strcmp(argv[1], "--version") == 0) {
    std::printf("gpsplace 0.1.0\n");
    return 0;
  }
  for (const Command& c : kCommands) {
    if (c.run != nullptr && std::strcmp(argv[1], c.name) == 0) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "gpsplace: unknown command '%s'\n\n", argv[1]);
  print_usage(stderr);
  return 2;
}
