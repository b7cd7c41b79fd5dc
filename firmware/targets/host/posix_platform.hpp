#pragma once
// The controller's Platform (firmware/app/platform.hpp) on a POSIX host: the byte stream is a
// pair of file descriptors (stdin/stdout of the process), the watchdog clock and the work clock
// are CLOCK_MONOTONIC (ms and ns).
#include "platform.hpp"

namespace gpsplace::target_host {

struct PosixStream {
  int read_fd;
  int write_fd;
  int poll_timeout_ms;  // how long a read waits for bytes before reporting none
};

app::Platform posix_platform(PosixStream* stream);

}  // namespace gpsplace::target_host
