#pragma once
// One control step of the blob's CNN policy (paper section III; eq. 6 with the CNN's action):
//
//   a_t = cnn_infer(image_t, x_t[0 : J]) + L eps_t,  eps_t ~ N(0, I) (or no noise),
//   setpoint = safety_clamp(theta_t, a_t)  (safety_clamp.hpp),  increment = setpoint - theta_t.
//
// L is the lower Cholesky factor of the policy covariance (dU x dU, row-major), supplied by the
// caller: the trainer's exploration noise for the CNN's noisy samples (BADMM's estimate, the
// inverse mean precision); the deployed policy runs without noise. The noise is added as in the
// TVLG executor: eps drawn for i = 0..dU-1, then a_i += L_il eps_l for l = 0..i, each product
// rounded before the add.
#include <stdint.h>

#include "gpsplace/blob_view.hpp"
#include "gpsplace/cnn.hpp"
#include "gpsplace/rng.hpp"
#include "gpsplace/status.hpp"

namespace gpsplace {

// `workspace` from cnn_prepare(blob.cnn, ...). state: x_t (build_state, layout.state_dim
// floats), of which the CNN reads the first J = joint_dim: [q (n), qd (n)] (rad, rad/s) when
// J = 2n, all of x when J = dX (blob.hpp); with the normalisation section's phase input the
// first J - 1, and t / (T - 1) as the last input (t clamped to T - 1; T = blob.tvlg.horizon).
// t: the control step, 0-based. theta = q. `noise_chol` may be null only when `noise` is null.
// Writes n floats to action (the CNN's output plus noise, unclamped), increment and setpoint.
// kNoCnnPolicy without CNN sections; kCnnInferenceFailed with *cnn_status (nullable) set when
// cnn_infer refuses the image (kImageSizeMismatch: the camera does not match the network);
// kNonFiniteAction, with the hold in increment and setpoint, when the action has a NaN or Inf.
// The phase input of step t of a horizon of T steps: t / (T - 1) in [0, 1], t clamped to T - 1;
// 0 when T < 2.
float cnn_control_phase(uint32_t t, uint32_t horizon);

Status cnn_policy_step(const BlobView& blob, const CnnWorkspace& workspace, const CnnImage& image,
                       const float* state, uint32_t t, const float* theta, const float* noise_chol,
                       Rng* noise, float* action, float* increment, float* setpoint,
                       CnnStatus* cnn_status);

}  // namespace gpsplace
