// Child processes for the runtimes under test (runtime_process.hpp).
#include "hil/runtime_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "blob/qemu_runner.hpp"
#include "firmware/targets/mps2-an386/board.hpp"

namespace gpsplace::hil {
namespace {

std::string errno_text() { return std::strerror(errno); }

std::string make_temp_dir() {
  const char* base = std::getenv("TMPDIR");
  std::string pattern = std::string(base != nullptr && *base != '\0' ? base : "/tmp") + "/gpsplace-hil-XXXXXX";
  // sockaddr_un paths are short (108 bytes): fall back to /tmp for a long TMPDIR.
  if (pattern.size() > 80) pattern = "/tmp/gpsplace-hil-XXXXXX";
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr) throw RuntimeStartError("cannot create a temporary directory: " + errno_text());
  return buf.data();
}

std::string hex_address(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

// fork + exec with stdin/stdout from the given fds (-1: /dev/null) and stdout+stderr of the
// child's diagnostics to `log_path` (stdout only when child_stdout is -1).
pid_t spawn(const std::vector<std::string>& argv, int child_stdin, int child_stdout, const std::string& log_path) {
  const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (log_fd < 0) throw RuntimeStartError("cannot create " + log_path + ": " + errno_text());
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    throw RuntimeStartError("fork failed: " + errno_text());
  }
  if (pid == 0) {
    // Child: die with the parent; wire the standard streams; exec.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    const int null_fd = ::open("/dev/null", O_RDWR);
    ::dup2(child_stdin >= 0 ? child_stdin : null_fd, STDIN_FILENO);
    ::dup2(child_stdout >= 0 ? child_stdout : log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    std::fprintf(stderr, "cannot execute %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(log_fd);
  return pid;
}

std::string executable_dir() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : self.parent_path().string();
}

}  // namespace

std::string default_fw_host_path() {
  if (const char* env = std::getenv("GPSPLACE_FW_HOST"); env != nullptr && *env != '\0') return env;
  const std::string beside = executable_dir() + "/gpsplace_fw_host";
  if (::access(beside.c_str(), X_OK) == 0) return beside;
  return GPSPLACE_FW_HOST_PATH;
}

std::string default_hil_image_path(bool icount) {
  if (const char* env = std::getenv("GPSPLACE_HIL_IMAGE"); env != nullptr && *env != '\0') return env;
  return host::default_firmware_image_dir() + (icount ? "/gpsplace_hil_poll.elf" : "/gpsplace_hil.elf");
}

std::unique_ptr<RuntimeProcess> RuntimeProcess::start_host(const std::string& fw_host_path,
                                                           const std::string& blob_path) {
  if (::access(fw_host_path.c_str(), X_OK) != 0) {
    throw RuntimeStartError("host runtime not found: " + fw_host_path +
                            " (build the target gpsplace_fw_host, or set GPSPLACE_FW_HOST)");
  }
  std::unique_ptr<RuntimeProcess> p(new RuntimeProcess());
  p->description_ = "host runtime " + fw_host_path;
  p->temp_dir_ = make_temp_dir();
  p->log_path_ = p->temp_dir_ + "/runtime.log";
  int to_child[2], from_child[2];
  if (::pipe2(to_child, O_CLOEXEC) != 0) throw RuntimeStartError("pipe failed: " + errno_text());
  if (::pipe2(from_child, O_CLOEXEC) != 0) {
    ::close(to_child[0]);
    ::close(to_child[1]);
    throw RuntimeStartError("pipe failed: " + errno_text());
  }
  try {
    p->pid_ = spawn({fw_host_path, blob_path}, to_child[0], from_child[1], p->log_path_);
  } catch (...) {
    for (int fd : {to_child[0], to_child[1], from_child[0], from_child[1]}) ::close(fd);
    throw;
  }
  ::close(to_child[0]);
  ::close(from_child[1]);
  p->write_fd_ = to_child[1];
  p->read_fd_ = from_child[0];
  return p;
}

std::unique_ptr<RuntimeProcess> RuntimeProcess::start_qemu(const std::string& qemu_arg, const std::string& image_path,
                                                           const std::string& blob_path, bool icount,
                                                           double connect_timeout_s) {
  const std::string qemu = qemu_arg.empty() ? host::find_qemu_system_arm() : qemu_arg;
  if (qemu.empty()) {
    throw RuntimeStartError("qemu-system-arm not found in PATH (install the Debian package qemu-system-arm)");
  }
  if (::access(qemu.c_str(), X_OK) != 0) throw RuntimeStartError("qemu-system-arm not executable: " + qemu);
  if (::access(image_path.c_str(), R_OK) != 0) {
    throw RuntimeStartError("firmware image not found: " + image_path +
                            " (build the host tree with arm-none-eabi-gcc installed, or set GPSPLACE_HIL_IMAGE)");
  }
  if (::access(blob_path.c_str(), R_OK) != 0) throw RuntimeStartError("cannot read blob file " + blob_path);
  std::unique_ptr<RuntimeProcess> p(new RuntimeProcess());
  p->description_ = "qemu-system-arm (mps2-an386) with " + image_path;
  p->temp_dir_ = make_temp_dir();
  p->log_path_ = p->temp_dir_ + "/qemu.log";
  const std::string socket_path = p->temp_dir_ + "/uart0.sock";

  const int listener = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listener < 0) throw RuntimeStartError("socket failed: " + errno_text());
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", socket_path.c_str());
  if (::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listener, 1) != 0) {
    const std::string why = errno_text();
    ::close(listener);
    throw RuntimeStartError("cannot listen on " + socket_path + ": " + why);
  }
  std::vector<std::string> argv = {
      qemu, "-machine", "mps2-an386", "-nographic", "-monitor", "none",
      "-semihosting-config", "enable=on,target=native", "-kernel", image_path,
      "-device", "loader,file=" + blob_path + ",addr=" + hex_address(board::kBlobAddress) + ",force-raw=on",
      "-chardev", "socket,id=link,path=" + socket_path, "-serial", "chardev:link"};
  if (icount) {
    argv.push_back("-icount");
    argv.push_back("shift=0");
  }
  try {
    p->pid_ = spawn(argv, -1, -1, p->log_path_);
  } catch (...) {
    ::close(listener);
    throw;
  }
  // Wait for QEMU's chardev to connect (it does so while starting), or for QEMU to give up.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(connect_timeout_s);
  int conn = -1;
  while (conn < 0) {
    pollfd pfd{listener, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, 20);
    if (ready > 0) {
      conn = ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
      if (conn >= 0) break;
    }
    if (!p->running()) {
      ::close(listener);
      throw RuntimeStartError("qemu-system-arm exited before connecting its UART: " + p->diagnostics());
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::close(listener);
      throw RuntimeStartError("qemu-system-arm did not connect its UART within " +
                              std::to_string(connect_timeout_s) + " s: " + p->diagnostics());
    }
  }
  ::close(listener);
  p->read_fd_ = conn;
  p->write_fd_ = conn;
  return p;
}

bool RuntimeProcess::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    pid_ = -1;
    return false;
  }
  return true;
}

std::string RuntimeProcess::diagnostics() const {
  std::ifstream in(log_path_, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.size() > 4000) text = "..." + text.substr(text.size() - 4000);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text.empty() ? "(no output)" : text;
}

void RuntimeProcess::stop() {
  if (write_fd_ >= 0) ::close(write_fd_);
  if (read_fd_ >= 0 && read_fd_ != write_fd_) ::close(read_fd_);
  read_fd_ = write_fd_ = -1;
  if (pid_ > 0) {
    // The host runtime exits at end of stream; QEMU needs a signal. Either way, bounded.
    const auto grace = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
    bool exited = false;
    bool signalled = false;
    while (!exited) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_ || (r < 0 && errno == ECHILD)) {
        exited = true;
        break;
      }
      if (!signalled && std::chrono::steady_clock::now() > grace - std::chrono::milliseconds(150)) {
        ::kill(pid_, SIGTERM);
        signalled = true;
      }
      if (std::chrono::steady_clock::now() > grace) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    pid_ = -1;
  }
  if (!temp_dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(temp_dir_, ec);
    temp_dir_.clear();
  }
}

RuntimeProcess::~RuntimeProcess() { stop(); }

}  // namespace gpsplace::hil
