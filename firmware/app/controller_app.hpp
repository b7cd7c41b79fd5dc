#pragma once
// The controller application: one target loop (loop.hpp) behind the link (link.hpp). A pure
// core — state, received bytes and the current time in, reply bytes out — that runs unchanged
// on the host (firmware/targets/host) and on the Cortex-M4F (firmware/targets/mps2-an386);
// the platform glue only moves bytes and reads clocks (platform.hpp, main_loop.hpp).
//
// Per received frame:
//   hello           → hello-reply with the blob identity (its header CRC-32 field, total size,
//                     load status, dimensions)
//   arm             → loop_arm (watchdog from the message) → status
//   disarm          → loop_stop → status
//   status request  → status (counters)
//   sensor frame    → loop_step (validate, build x_t, controller, clamp) → setpoint; a frame
//                     repeating the last answered tick is answered again without stepping
//                     (the host resends when a reply is late), so a resend cannot advance t
//   image chunk     → counted as unsupported (framing only until the CNN loop takes images)
// Between frames app_poll runs the loop's watchdog: a running loop that receives no frame for
// more than watchdog_ms faults (kSensorTimeout) and holds its last safe setpoint; a fault
// message is sent on every entry into fault. Rejected bytes and frames are counted by reason.
//
// Replies are queued in the app's output buffer (no I/O inside the core): the glue sends
// app_output() and calls app_output_clear() after each app_receive/app_poll. app_receive stops
// consuming input while the queue lacks room for one more reply, so nothing is ever dropped.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/arena.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/link.hpp"
#include "gpsplace/loop.hpp"
#include "gpsplace/status.hpp"

namespace gpsplace::app {

constexpr uint16_t kFirmwareVersion = 1;
constexpr size_t kAppOutputCapacity = 512;  // bytes: several replies (the largest, status, is 80)
constexpr size_t kAppLargestReply = kLinkOverhead + kLinkStatusSize;

struct ControllerApp {
  // The blob, read in place (flash on the target, a caller buffer on the host).
  BlobView blob;
  Status blob_status;  // of blob_load; the loop can be armed only when kOk
  uint32_t blob_crc;   // the header's CRC-32 field and total_size, as stored (the identity)
  uint32_t blob_size;

  LoopModel model;
  Loop loop;
  Status last_status;  // of the last arm, disarm or step

  LinkDecoder decoder;
  LinkCounters counters;
  uint16_t tx_sequence;

  // The last answered sensor frame (duplicate detection) and its reply.
  bool answered_any;
  LinkSetpoint last_reply;

  // Processing time per control tick on the platform's work clock (see app_account_work).
  uint32_t work_clock_hz;
  uint64_t work_pending;  // counts since the previous control tick
  uint64_t work_total;    // counts of completed control ticks
  uint32_t work_max;
  bool tick_completed;    // set when a fresh setpoint was queued, cleared by app_account_work
  bool work_discard;      // set by arming: the current call's work belongs to no tick

  uint8_t output[kAppOutputCapacity];
  size_t output_size;
};

// Loads the blob at `blob_bytes` (4-byte aligned; `blob_capacity` bytes readable) and boots the
// loop with memory from `arena_memory`. Always leaves the app able to answer hello (with the
// blob's status) even when the blob is invalid or the arena too small; returns that status.
// `work_clock_hz` is the rate of the counts the glue passes to app_account_work.
Status app_init(ControllerApp* app, const uint8_t* blob_bytes, size_t blob_capacity,
                uint8_t* arena_memory, size_t arena_bytes, uint32_t work_clock_hz);

// Feeds received bytes at time `now_ms`; returns how many were consumed (fewer than `size`
// only when the output queue is full: send it, clear it, and call again with the rest).
size_t app_receive(ControllerApp* app, const uint8_t* bytes, size_t size, uint32_t now_ms);

// The watchdog: call whenever no bytes arrive (and may be called at any time).
void app_poll(ControllerApp* app, uint32_t now_ms);

// Queued reply bytes.
inline const uint8_t* app_output(const ControllerApp& app) { return app.output; }
inline size_t app_output_size(const ControllerApp& app) { return app.output_size; }
inline void app_output_clear(ControllerApp* app) { app->output_size = 0; }

// Adds `counts` of work-clock time spent in the last app_receive call. The time since the
// previous control tick is booked to the tick whose setpoint this call queued; the call that
// armed the loop is booked to no tick.
void app_account_work(ControllerApp* app, uint32_t counts);

// The status message of the app now.
LinkStatus app_status(const ControllerApp& app);

}  // namespace gpsplace::app
