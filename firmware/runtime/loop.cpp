// Target loop state machine (loop.hpp).
#include "gpsplace/loop.hpp"

#include "gpsplace/finite.hpp"

#include <string.h>

namespace gpsplace {
namespace {

// The held state: the last safe setpoint (if any), no increment, nothing new.
void fill_held(const Loop& loop, uint32_t joints, Status status, LoopOutput* out) {
  out->state = loop.state;
  out->status = status;
  out->setpoint_valid = loop.setpoint_valid;
  out->new_setpoint = false;
  for (uint32_t i = 0; i < kMaxJoints; ++i) {
    out->setpoint[i] = (loop.setpoint_valid && i < joints) ? loop.setpoint[i] : 0.0f;
    out->increment[i] = 0.0f;
  }
}

Status enter_fault(Loop* loop, Status reason) {
  loop->state = LoopState::kFault;
  loop->fault_reason = reason;
  return reason;
}

}  // namespace

const char* loop_state_name(LoopState state) {
  switch (state) {
    case LoopState::kBoot: return "boot";
    case LoopState::kIdle: return "idle";
    case LoopState::kRunning: return "running";
    case LoopState::kDone: return "done";
    case LoopState::kFault: return "fault";
  }
  return "unknown";
}

LoopParams loop_default_params() {
  LoopParams p;
  p.joint_limit_margin = 0.05f;
  p.max_joint_speed = 4.0f;
  p.watchdog_ticks = 0;
  return p;
}

Status loop_boot(const LoopModel& model, Loop* loop, Arena* arena) {
  if (loop == nullptr || model.blob == nullptr) return Status::kNullArgument;
  memset(loop, 0, sizeof *loop);
  loop->state = LoopState::kBoot;
  const Status st = tvlg_workspace_init(*model.blob, arena, &loop->workspace);
  if (st != Status::kOk) return st;
  loop->state = LoopState::kIdle;
  return Status::kOk;
}

Status loop_arm(const LoopModel& model, Loop* loop, uint32_t condition, uint64_t seed, bool noise,
                uint32_t tick) {
  if (loop == nullptr || model.blob == nullptr) return Status::kNullArgument;
  if (loop->state == LoopState::kBoot || loop->state == LoopState::kRunning) {
    return Status::kInvalidTransition;
  }
  if (condition >= model.blob->tvlg.conditions) return Status::kConditionOutOfRange;
  loop->condition = condition;
  loop->t = 0;
  loop->last_tick = tick;
  loop->noise = noise;
  rng_seed(&loop->rng, seed);
  loop->fault_reason = Status::kOk;
  loop->state = LoopState::kRunning;
  return Status::kOk;
}

Status loop_check_frame(const LoopModel& model, const SensorFrame& frame) {
  const SafetyView& safety = model.blob->safety;
  const uint32_t n = safety.joints;
  if (!all_finite(frame.q, n) || !all_finite(frame.qd, n) ||
      !all_finite(frame.flange_position, 3) || !all_finite(frame.flange_rotation, 9) ||
      !all_finite(frame.flange_velocity, 3) || !all_finite(frame.flange_angular_velocity, 3)) {
    return Status::kSensorNonFinite;
  }
  const float margin = model.params.joint_limit_margin;
  for (uint32_t i = 0; i < n; ++i) {
    if (frame.q[i] < safety.lower[i] - margin || frame.q[i] > safety.upper[i] + margin) {
      return Status::kSensorJointOutOfRange;
    }
    const float speed = frame.qd[i] < 0.0f ? -frame.qd[i] : frame.qd[i];
    if (speed > model.params.max_joint_speed) return Status::kSensorVelocityTooHigh;
  }
  return Status::kOk;
}

Status loop_stop(const LoopModel& model, Loop* loop, uint32_t tick, LoopOutput* out) {
  if (loop == nullptr || out == nullptr || model.blob == nullptr) return Status::kNullArgument;
  (void)tick;
  if (loop->state != LoopState::kRunning) {
    fill_held(*loop, model.blob->safety.joints, Status::kInvalidTransition, out);
    return Status::kInvalidTransition;
  }
  loop->state = LoopState::kIdle;
  fill_held(*loop, model.blob->safety.joints, Status::kOk, out);
  return Status::kOk;
}

Status loop_poll(const LoopModel& model, Loop* loop, uint32_t tick, LoopOutput* out) {
  if (loop == nullptr || out == nullptr || model.blob == nullptr) return Status::kNullArgument;
  Status status = loop->state == LoopState::kFault ? loop->fault_reason : Status::kOk;
  if (loop->state == LoopState::kRunning && model.params.watchdog_ticks != 0 &&
      tick - loop->last_tick > model.params.watchdog_ticks) {
    status = enter_fault(loop, Status::kSensorTimeout);
  }
  fill_held(*loop, model.blob->safety.joints, status, out);
  return status;
}

Status loop_step(const LoopModel& model, Loop* loop, const SensorFrame& frame, uint32_t tick,
                 LoopOutput* out) {
  if (loop == nullptr || out == nullptr || model.blob == nullptr) return Status::kNullArgument;
  const BlobView& blob = *model.blob;
  const uint32_t n = blob.safety.joints;
  if (loop->state != LoopState::kRunning) {
    const Status refused =
        loop->state == LoopState::kFault ? Status::kFaulted : Status::kInvalidTransition;
    fill_held(*loop, n, refused, out);
    return refused;
  }
  if (model.params.watchdog_ticks != 0 && tick - loop->last_tick > model.params.watchdog_ticks) {
    const Status st = enter_fault(loop, Status::kSensorTimeout);
    fill_held(*loop, n, st, out);
    return st;
  }
  Status st = loop_check_frame(model, frame);
  if (st != Status::kOk) {
    enter_fault(loop, st);
    fill_held(*loop, n, st, out);
    return st;
  }
  TvlgWorkspace& ws = loop->workspace;
  build_state(blob.layout, frame, ws.x);
  // Finite but absurd flange values (a rotation entry of 1e30) overflow in build_state: a
  // state that is not finite is a bad frame too, and never reaches the controller.
  if (!all_finite(ws.x, blob.layout.state_dim)) {
    enter_fault(loop, Status::kSensorNonFinite);
    fill_held(*loop, n, Status::kSensorNonFinite, out);
    return Status::kSensorNonFinite;
  }
  st = tvlg_step(blob, &ws, loop->condition, loop->t, ws.x, frame.q, loop->noise ? &loop->rng : nullptr,
                 out->increment, out->setpoint);
  if (st != Status::kOk) {
    enter_fault(loop, st);
    fill_held(*loop, n, st, out);
    return st;
  }
  for (uint32_t i = 0; i < n; ++i) loop->setpoint[i] = out->setpoint[i];
  for (uint32_t i = n; i < kMaxJoints; ++i) {
    out->setpoint[i] = 0.0f;
    out->increment[i] = 0.0f;
  }
  loop->setpoint_valid = true;
  loop->last_tick = tick;
  loop->t += 1;
  if (loop->t >= blob.tvlg.horizon) loop->state = LoopState::kDone;
  out->state = loop->state;
  out->status = Status::kOk;
  out->setpoint_valid = true;
  out->new_setpoint = true;
  return Status::kOk;
}

}  // namespace gpsplace
