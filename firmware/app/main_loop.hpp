#pragma once
// The controller's main loop, the same on every target: read what has arrived, hand it to the
// application core, send its replies, run the watchdog; forever, or until the stream ends.
#include "controller_app.hpp"
#include "platform.hpp"

namespace gpsplace::app {

enum class MainLoopExit : uint8_t {
  kStreamClosed,  // read reported the end of the stream
  kWriteFailed,   // the host went away while a reply was being sent
};

// Runs `app` (initialised by app_init) on `platform`. Only the time spent in app_receive is
// booked as work (link decode + loop step + encode into the output queue); sending the replies
// is I/O and is not.
MainLoopExit app_run(ControllerApp* app, const Platform& platform);

}  // namespace gpsplace::app
