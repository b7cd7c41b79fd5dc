// gpsplace_fw_host — the controller firmware as a host process:
//
//   gpsplace_fw_host BLOB_FILE
//
// Loads the blob from the file into a fixed buffer (the host's stand-in for flash) and runs the
// controller application (firmware/app) on the link over stdin (host → controller) and stdout
// (controller → host) until stdin closes. Diagnostics go to stderr. Exit codes: 0 the stream
// ended, 1 a write failed, 2 bad usage or an unreadable blob file. An invalid blob is not an
// exit: the application answers hello with its load status and refuses to arm.
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "controller_app.hpp"
#include "main_loop.hpp"
#include "posix_platform.hpp"

namespace {

constexpr size_t kBlobCapacity = 512u * 1024u;  // as the Cortex-M4F image's blob region
alignas(16) uint8_t g_blob[kBlobCapacity];
alignas(16) uint8_t g_arena[4096];
gpsplace::app::ControllerApp g_app;

// Reads the whole file into g_blob; returns its size, or -1 with a message on stderr.
long read_blob(const char* path) {
  const int fd = ::open(path, O_RDONLY);
  if (fd < 0) {
    fprintf(stderr, "gpsplace_fw_host: cannot open blob file %s: %s\n", path, strerror(errno));
    return -1;
  }
  size_t size = 0;
  for (;;) {
    if (size == kBlobCapacity) {
      uint8_t extra;
      if (::read(fd, &extra, 1) > 0) {
        fprintf(stderr, "gpsplace_fw_host: %s is larger than the %zu-byte blob region\n", path, kBlobCapacity);
        ::close(fd);
        return -1;
      }
      break;
    }
    const ssize_t got = ::read(fd, g_blob + size, kBlobCapacity - size);
    if (got < 0) {
      if (errno == EINTR) continue;
      fprintf(stderr, "gpsplace_fw_host: cannot read %s: %s\n", path, strerror(errno));
      ::close(fd);
      return -1;
    }
    if (got == 0) break;
    size += static_cast<size_t>(got);
  }
  ::close(fd);
  return static_cast<long>(size);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace gpsplace;
  if (argc != 2 || strcmp(argv[1], "--help") == 0) {
    fprintf(stderr, "usage: gpsplace_fw_host BLOB_FILE   (link on stdin/stdout)\n");
    return 2;
  }
  const long size = read_blob(argv[1]);
  if (size < 0) return 2;
  ::signal(SIGPIPE, SIG_IGN);  // a closed pipe makes write fail instead of killing us
  const Status loaded = app::app_init(&g_app, g_blob, static_cast<size_t>(size), g_arena, sizeof g_arena,
                                      1000000000u);
  if (loaded != Status::kOk) {
    fprintf(stderr, "gpsplace_fw_host: blob %s: %s (answering hello only)\n", argv[1], status_name(loaded));
  }
  target_host::PosixStream stream{STDIN_FILENO, STDOUT_FILENO, 1};
  const app::MainLoopExit exit = app::app_run(&g_app, target_host::posix_platform(&stream));
  return exit == app::MainLoopExit::kStreamClosed ? 0 : 1;
}
