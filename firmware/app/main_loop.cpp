// The controller's main loop (main_loop.hpp).
#include "main_loop.hpp"

namespace gpsplace::app {
namespace {

constexpr size_t kReadChunk = 256;  // bytes taken from the platform per read

bool flush(ControllerApp* app, const Platform& platform) {
  const size_t size = app_output_size(*app);
  if (size == 0) return true;
  const bool ok = platform.write(platform.context, app_output(*app), size);
  app_output_clear(app);
  return ok;
}

}  // namespace

MainLoopExit app_run(ControllerApp* app, const Platform& platform) {
  uint8_t chunk[kReadChunk];
  for (;;) {
    const int32_t got = platform.read(platform.context, chunk, sizeof chunk);
    if (got < 0) return MainLoopExit::kStreamClosed;
    if (got == 0) {
      // Nothing arrived: only the watchdog runs (idle time is not work).
      app_poll(app, platform.now_ms(platform.context));
      if (!flush(app, platform)) return MainLoopExit::kWriteFailed;
      continue;
    }
    size_t used = 0;
    while (used < static_cast<size_t>(got)) {
      const uint32_t now = platform.now_ms(platform.context);
      const uint32_t start = platform.work_counts(platform.context);
      used += app_receive(app, chunk + used, static_cast<size_t>(got) - used, now);
      app_account_work(app, platform.work_counts(platform.context) - start);
      if (!flush(app, platform)) return MainLoopExit::kWriteFailed;
    }
  }
}

}  // namespace gpsplace::app
