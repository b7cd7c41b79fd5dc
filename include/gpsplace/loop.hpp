#pragma once
// The target control loop as a pure state machine: every call takes the constant model (blob +
// parameters), the mutable loop data and the current tick, and returns what to command.
//
//   boot --loop_boot--> idle --loop_arm--> running --(T steps)--> done
//                        ^                 |   |  \--(bad sensor frame, watchdog)--> fault
//                        +----loop_stop----+   +-- loop_arm again from idle, done or fault
//
// Sensor validation (running): any NaN/Inf, a joint more than `joint_limit_margin` outside the
// safety limits, |qd| above `max_joint_speed`, or finite flange values so large that the state
// x_t built from them is not finite (kSensorNonFinite) faults the loop. In fault the loop holds the
// last safe setpoint and never emits a new one until it is re-armed; a bad frame never reaches
// a setpoint.
#include <stdint.h>

#include "gpsplace/arena.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/limits.hpp"
#include "gpsplace/rng.hpp"
#include "gpsplace/state.hpp"
#include "gpsplace/status.hpp"
#include "gpsplace/tvlg.hpp"

namespace gpsplace {

enum class LoopState : uint8_t { kBoot, kIdle, kRunning, kDone, kFault };

const char* loop_state_name(LoopState state);

struct LoopParams {
  float joint_limit_margin;  // rad a measured joint may lie outside [lower, upper]
  float max_joint_speed;     // rad/s bound on every |qd_i|
  uint32_t watchdog_ticks;   // most ticks between frames while running; 0 disables
};

// margin 0.05 rad, 4 rad/s (above the UR10's 3.14 rad/s joint limits), watchdog off.
LoopParams loop_default_params();

struct LoopModel {
  const BlobView* blob;
  LoopParams params;
};

struct Loop {
  LoopState state;
  Status fault_reason;  // why the loop is in fault (kOk otherwise)
  uint32_t condition;
  uint32_t t;           // control steps done in this episode
  uint32_t last_tick;   // tick of the last accepted frame or of arming
  bool noise;
  Rng rng;
  bool setpoint_valid;
  float setpoint[kMaxJoints];  // the last safe setpoint, held in idle, done and fault
  TvlgWorkspace workspace;
};

struct LoopOutput {
  LoopState state;
  Status status;        // kOk, the fault reason, or why a command was refused
  bool setpoint_valid;  // false: no safe setpoint yet (the servo keeps its own position)
  bool new_setpoint;    // a setpoint computed from this frame
  float setpoint[kMaxJoints];   // rad; the held one when !new_setpoint
  float increment[kMaxJoints];  // rad; setpoint - theta when new_setpoint, else 0
};

// boot -> idle: carves the workspace from `arena` (runtime_arena_bytes(*model.blob) bytes).
Status loop_boot(const LoopModel& model, Loop* loop, Arena* arena);

// idle, done or fault -> running for one episode of `condition`, noise from `seed` if `noise`.
Status loop_arm(const LoopModel& model, Loop* loop, uint32_t condition, uint64_t seed, bool noise,
                uint32_t tick);

// One control tick with a sensor frame. Always fills `out`; returns out->status.
Status loop_step(const LoopModel& model, Loop* loop, const SensorFrame& frame, uint32_t tick,
                 LoopOutput* out);

// running -> idle (an episode ended early by the operator or the host): holds the setpoint.
Status loop_stop(const LoopModel& model, Loop* loop, uint32_t tick, LoopOutput* out);

// A tick without a frame: applies the watchdog while running. Fills `out` with the held state.
Status loop_poll(const LoopModel& model, Loop* loop, uint32_t tick, LoopOutput* out);

// Sensor-frame check used by loop_step (exposed for the link layer and tests).
Status loop_check_frame(const LoopModel& model, const SensorFrame& frame);

}  // namespace gpsplace
