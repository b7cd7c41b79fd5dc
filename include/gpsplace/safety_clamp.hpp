#pragma once
// The safety clamp every policy's action passes before it becomes a setpoint (eq. 6 plus the
// blob's safety section): the increment first, to +-max_increment, then the absolute position,
// to the joint limits:
//   step_i     = clamp(u_i, -m_i, m_i)
//   setpoint_i = clamp(theta_i + step_i, lower_i, upper_i)
//   increment_i = setpoint_i - theta_i   (the action the trainer records)
// The TVLG executor (tvlg.cpp) and the CNN step (cnn_step.cpp) both call it, so a TVLG and a CNN
// action of the same value give the same setpoint bits.
//
// An action that is not finite is never turned into motion. Finite blob values can still
// overflow (gains of 1e38 of opposite signs make K x = Inf - Inf = NaN), and a NaN passes every
// comparison of the clamp unchanged; so when any u_i is NaN or Inf the clamp writes the hold of
// safety_hold for all joints instead and returns Status::kNonFiniteAction. (The dU = 6 assembly
// of tvlg.cpp does the same in its own registers.)
#include <stdint.h>

#include "gpsplace/blob_view.hpp"
#include "gpsplace/finite.hpp"
#include "gpsplace/status.hpp"

namespace gpsplace {

// The hold: no step, setpoint_i = clamp(theta_i, lower_i, upper_i) (what safety_clamp gives for
// u = 0), increment_i = setpoint_i - theta_i.
inline void safety_hold(const SafetyView& safety, const float* theta, uint32_t n, float* increment,
                        float* setpoint) {
  for (uint32_t i = 0; i < n; ++i) {
    float target = theta[i];
    target = target > safety.upper[i] ? safety.upper[i] : target;
    target = target < safety.lower[i] ? safety.lower[i] : target;
    setpoint[i] = target;
    increment[i] = target - theta[i];
  }
}

// u, theta: n floats (rad); writes n floats to increment and setpoint (rad). kOk, or
// kNonFiniteAction with the hold.
inline Status safety_clamp(const SafetyView& safety, const float* u, const float* theta, uint32_t n,
                           float* increment, float* setpoint) {
  if (!all_finite(u, n)) {
    safety_hold(safety, theta, n, increment, setpoint);
    return Status::kNonFiniteAction;
  }
  for (uint32_t i = 0; i < n; ++i) {
    const float m = safety.max_increment[i];
    float step = u[i];
    step = step > m ? m : step;
    step = step < -m ? -m : step;
    float target = theta[i] + step;
    target = target > safety.upper[i] ? safety.upper[i] : target;
    target = target < safety.lower[i] ? safety.lower[i] : target;
    setpoint[i] = target;
    increment[i] = target - theta[i];
  }
  return Status::kOk;
}

}  // namespace gpsplace
