#pragma once
// What a target provides to run the controller application (main_loop.hpp): a byte stream to
// the host and two clocks. Each target implements these in its own folder
// (firmware/targets/host: pipes and CLOCK_MONOTONIC; firmware/targets/mps2-an386: UART0 and
// SysTick).
#include <stddef.h>
#include <stdint.h>

namespace gpsplace::app {

struct Platform {
  void* context;
  // Non-blocking: copies up to `capacity` received bytes and returns how many (0: none yet);
  // negative when the stream has ended for good (the host closed it).
  int32_t (*read)(void* context, uint8_t* buffer, size_t capacity);
  // Sends all `size` bytes (may wait for the line); false if the stream is gone.
  bool (*write)(void* context, const uint8_t* bytes, size_t size);
  // Milliseconds on a monotonic clock (wraps at 2^32; only differences are used): the loop's
  // watchdog tick.
  uint32_t (*now_ms)(void* context);
  // A fine monotonic counter for measuring processing time (wraps; differences only), and its
  // rate in counts per second.
  uint32_t (*work_counts)(void* context);
  uint32_t work_clock_hz;
};

}  // namespace gpsplace::app
