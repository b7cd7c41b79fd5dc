// POSIX Platform (posix_platform.hpp).
#include "posix_platform.hpp"

#include <errno.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

namespace gpsplace::target_host {
namespace {

int32_t stream_read(void* context, uint8_t* buffer, size_t capacity) {
  PosixStream* s = static_cast<PosixStream*>(context);
  pollfd p{s->read_fd, POLLIN, 0};
  const int ready = ::poll(&p, 1, s->poll_timeout_ms);
  if (ready < 0) return errno == EINTR ? 0 : -1;
  if (ready == 0) return 0;
  const ssize_t got = ::read(s->read_fd, buffer, capacity);
  if (got > 0) return static_cast<int32_t>(got);
  if (got < 0 && (errno == EINTR || errno == EAGAIN)) return 0;
  return -1;  // end of stream, or an error that will not go away
}

bool stream_write(void* context, const uint8_t* bytes, size_t size) {
  PosixStream* s = static_cast<PosixStream*>(context);
  while (size > 0) {
    const ssize_t put = ::write(s->write_fd, bytes, size);
    if (put < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    bytes += put;
    size -= static_cast<size_t>(put);
  }
  return true;
}

uint64_t monotonic_ns() {
  timespec ts;
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<uint64_t>(ts.tv_nsec);
}

uint32_t now_ms(void*) { return static_cast<uint32_t>(monotonic_ns() / 1000000ull); }
uint32_t work_counts(void*) { return static_cast<uint32_t>(monotonic_ns()); }

}  // namespace

app::Platform posix_platform(PosixStream* stream) {
  app::Platform p;
  p.context = stream;
  p.read = stream_read;
  p.write = stream_write;
  p.now_ms = now_ms;
  p.work_counts = work_counts;
  p.work_clock_hz = 1000000000u;
  return p;
}

}  // namespace gpsplace::target_host
