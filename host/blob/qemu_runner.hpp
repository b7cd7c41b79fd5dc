#pragma once
// Running the Cortex-M4F images under qemu-system-arm (machine mps2-an386, semihosting) from host
// tools and tests, with host files placed in the image's memory by -device loader.
#include <cstdint>
#include <string>
#include <vector>

namespace gpsplace::host {

// Directory of the images built by the firmware external project of this build tree.
std::string default_firmware_image_dir();

// Absolute path of qemu-system-arm found through PATH, or "" when it is not installed.
std::string find_qemu_system_arm();

struct QemuFile {
  std::string path;
  uint32_t address;
};

struct QemuRun {
  bool launched = false;  // false: qemu missing or could not be started (see error)
  int exit_code = -1;     // the image's semihosting exit code (124: timed out)
  std::string output;     // everything the image printed (semihosting goes to stderr)
  std::string error;
};

// Runs `image` with each file loaded raw at its address; `icount` adds -icount shift=0
// (deterministic virtual time, 1 ns per instruction).
QemuRun run_qemu_image(const std::string& image, const std::vector<QemuFile>& files,
                       int timeout_seconds, bool icount = false);

// The fields of the replay image's result line (firmware/targets/mps2-an386/replay_main.cpp).
struct ReplayLine {
  std::string blob_status;
  std::string replay_status;
  uint32_t frames = 0;
  uint32_t setpoints = 0;
  uint32_t faults = 0;
  uint64_t hash = 0;
};

// Parses "blob=... replay=... frames=... setpoints=... faults=... hash=..."; false if absent.
bool parse_replay_line(const std::string& output, ReplayLine* line);

}  // namespace gpsplace::host
