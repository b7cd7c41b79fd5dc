#pragma once
// Executor of time-varying linear-Gaussian (TVLG) controllers (paper eq. 6):
//
//   u_t = K_t x_t + k_t + L_t eps_t,  eps_t ~ N(0, I) (or 0 with noise off),
//   setpoint = clamp(theta_t + clamp(u_t, -m, m), lower, upper),
//   increment = setpoint - theta_t   (the action the trainer records as u_t),
//
// with m, lower, upper from the safety section. Each output i is accumulated in a fixed order:
// acc = k_i, then acc += K_ij x_j for j = 0..dX-1, then acc += L_il eps_l for l = 0..i, each
// product rounded before the add (no FMA), so that every build gives the same bits.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/arena.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/rng.hpp"
#include "gpsplace/status.hpp"

namespace gpsplace {

// Mutable memory of the executor, carved from an arena sized by runtime_arena_bytes.
struct TvlgWorkspace {
  uint32_t state_dim;
  uint32_t action_dim;
  float* x;    // dX: a state buffer for build_state (the loop uses it)
  float* eps;  // dU: the last noise draw (zeros with noise off)
  float* u;    // dU: the last unclamped controller output K x + k + L eps
};

// Arena bytes the runtime needs for this blob (executor workspace and state buffer), including
// the slack for memory that is not 16-byte aligned.
size_t runtime_arena_bytes(const BlobView& blob);

Status tvlg_workspace_init(const BlobView& blob, Arena* arena, TvlgWorkspace* workspace);

// One control step of condition `condition` at time `t` (< T) from state x (dX floats) and
// measured joint angles theta (n floats). `noise` is the episode's generator, or null for the
// noiseless mean. Writes n floats to `increment` and `setpoint` (rad).
// kNonFiniteAction when u = K x + k (+ L eps) has a NaN or Inf (finite gains can overflow); the
// outputs are then the hold (setpoint = theta within the limits, safety_clamp.hpp).
Status tvlg_step(const BlobView& blob, TvlgWorkspace* workspace, uint32_t condition, uint32_t t,
                 const float* x, const float* theta, Rng* noise, float* increment,
                 float* setpoint);

}  // namespace gpsplace
