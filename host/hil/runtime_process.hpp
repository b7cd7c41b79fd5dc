#pragma once
// The controller runtime under test as a child process with a byte stream to it:
//   host:  gpsplace_fw_host BLOB, the link on its stdin/stdout pipes;
//   qemu:  qemu-system-arm -machine mps2-an386 with gpsplace_hil.elf, the blob placed at the
//          image's blob address by -device loader and UART0 on a Unix socket chardev that
//          connects to a socket this object listens on.
// The child is killed on every exit path: by the destructor (SIGTERM, then SIGKILL after a
// grace period), and by the kernel if this process dies first (PR_SET_PDEATHSIG). Its stdout
// and stderr (semihosting output, QEMU errors) go to a log file read by diagnostics().
#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace gpsplace::hil {

// A runtime that cannot be started: missing program or image, or a child that died early.
class RuntimeStartError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RuntimeProcess {
 public:
  // Throws RuntimeStartError naming the missing file.
  static std::unique_ptr<RuntimeProcess> start_host(const std::string& fw_host_path, const std::string& blob_path);
  // `qemu` empty: found through PATH. Waits up to `connect_timeout_s` for the UART to connect.
  static std::unique_ptr<RuntimeProcess> start_qemu(const std::string& qemu, const std::string& image_path,
                                                    const std::string& blob_path, bool icount,
                                                    double connect_timeout_s);
  ~RuntimeProcess();
  RuntimeProcess(const RuntimeProcess&) = delete;
  RuntimeProcess& operator=(const RuntimeProcess&) = delete;

  int read_fd() const { return read_fd_; }
  int write_fd() const { return write_fd_; }
  pid_t pid() const { return pid_; }
  // True while the child has not exited (reaps it when it has).
  bool running();
  // The child's output so far (last few KB), for error messages.
  std::string diagnostics() const;
  // Closes the stream and ends the child (idempotent).
  void stop();
  const std::string& description() const { return description_; }

 private:
  RuntimeProcess() = default;
  pid_t pid_ = -1;
  int read_fd_ = -1;
  int write_fd_ = -1;
  std::string temp_dir_;
  std::string log_path_;
  std::string description_;
};

// Default locations, overridable by environment variables:
//   GPSPLACE_FW_HOST     the host runtime program (default: beside this executable, else the
//                        build tree's bin/gpsplace_fw_host)
//   GPSPLACE_HIL_IMAGE   the Cortex-M4F image (default: the firmware build's gpsplace_hil.elf,
//                        or gpsplace_hil_poll.elf for instruction counts under -icount)
std::string default_fw_host_path();
std::string default_hil_image_path(bool icount = false);

}  // namespace gpsplace::hil
