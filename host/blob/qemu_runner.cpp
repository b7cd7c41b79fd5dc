// QEMU runner (qemu_runner.hpp). The command runs through /bin/sh with every argument
// single-quoted, under coreutils `timeout`.
#include "qemu_runner.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "firmware/targets/mps2-an386/board.hpp"

namespace gpsplace::host {
namespace {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

std::string hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

bool field(const std::string& text, const std::string& key, std::string* value) {
  const size_t at = text.find(key + "=");
  if (at == std::string::npos) return false;
  const size_t start = at + key.size() + 1;
  const size_t end = text.find_first_of(" \n", start);
  *value = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
  return true;
}

}  // namespace

std::string default_firmware_image_dir() { return GPSPLACE_FIRMWARE_IMAGE_DIR; }

namespace {

std::string find_in_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

}  // namespace

std::string find_qemu_system_arm() { return find_in_path("qemu-system-arm"); }

QemuRun run_qemu_image(const std::string& image, const std::vector<QemuFile>& files,
                       int timeout_seconds, bool icount) {
  QemuRun run;
  const std::string qemu = find_qemu_system_arm();
  if (qemu.empty()) {
    run.error = "qemu-system-arm not found in PATH (install the Debian package qemu-system-arm)";
    return run;
  }
  if (::access(image.c_str(), R_OK) != 0) {
    run.error = "firmware image not found: " + image + " (build the host tree with arm-none-eabi-gcc installed)";
    return run;
  }
  std::string timeout = find_in_path("timeout");
  if (timeout.empty()) timeout = "/usr/bin/timeout";
  std::string cmd = quote(timeout) + " " + std::to_string(timeout_seconds) + " " + quote(qemu) +
                    " -machine mps2-an386 -nographic -monitor none -serial none"
                    " -semihosting-config enable=on,target=native";
  if (icount) cmd += " -icount shift=0";
  cmd += " -kernel " + quote(image);
  for (const QemuFile& f : files) {
    cmd += " -device " + quote("loader,file=" + f.path + ",addr=" + hex(f.address) + ",force-raw=on");
  }
  cmd += " </dev/null 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    run.error = "cannot start " + qemu;
    return run;
  }
  char buf[4096];
  size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, pipe)) > 0) run.output.append(buf, got);
  const int status = ::pclose(pipe);
  run.launched = true;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (run.exit_code == 124) run.error = "qemu timed out after " + std::to_string(timeout_seconds) + " s";
  return run;
}

bool parse_replay_line(const std::string& output, ReplayLine* line) {
  std::string v;
  if (!field(output, "blob", &line->blob_status)) return false;
  if (!field(output, "replay", &line->replay_status)) return false;
  if (field(output, "frames", &v)) line->frames = static_cast<uint32_t>(std::stoul(v));
  if (field(output, "setpoints", &v)) line->setpoints = static_cast<uint32_t>(std::stoul(v));
  if (field(output, "faults", &v)) line->faults = static_cast<uint32_t>(std::stoul(v));
  if (!field(output, "hash", &v) || v.size() != 16) return false;
  line->hash = std::stoull(v, nullptr, 16);
  return true;
}

}  // namespace gpsplace::host
