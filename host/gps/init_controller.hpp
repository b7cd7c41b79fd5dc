#pragma once
// The initial controller (public GPS "init_lqr" style): an LQR on guessed dynamics of a
// position-servoed arm whose action is a joint increment (paper eq. 6), regulating the arm
// at its start pose.
//
// Guessed dynamics, with q = x[q_offset .. +dU), qd = x[qd_offset .. +dU), dt the control
// period in s:
//     q_{t+1} = q_t + u_t,   qd_{t+1} = u_t / dt,   p_{t+1} = p_t + J u_t,   pd_{t+1} = J u_t / dt
// for the object points p (if a point Jacobian J, 3P×dU, is given; otherwise every other state
// entry is held constant). Cost per step (×final_weight on the state terms at t = T−1):
//     ½ stiffness ‖q − q0‖² + ½ stiffness_vel ‖qd‖² + ½ action_cost ‖u‖².
// x0 (with qd = 0) is a fixed point of these dynamics at u = 0 and minimises the cost, so the
// mean action at x0 is 0 and the gains pull q back to q0 when it strays.
// The covariance is NOT the LQR's Quu⁻¹: it is set to init_var · I at every step, so the
// exploration noise is what the config asks for. init_var is the variance of each joint
// increment in rad² (0.01 rad² ⇒ σ = 0.1 rad ≈ 5.7° per step).
#include <vector>

#include <Eigen/Core>

#include "linear_gaussian_policy.hpp"
#include "status.hpp"

namespace gpsplace::gps {

struct InitControllerConfig {
  int T = 20;
  int dU = 6;
  double dt = 0.1;             // s
  Eigen::VectorXd x0;          // start state, dX entries
  int q_offset = 0;
  int qd_offset = 6;
  std::vector<int> point_offsets;           // optional, as PlacementCostConfig
  std::vector<int> point_velocity_offsets;  // optional, same count as point_offsets
  Eigen::MatrixXd point_jacobian;           // 3P×dU, ∂p/∂q at x0; empty ⇒ points held
  double init_var = 0.01;      // rad²
  double stiffness = 1.0;      // 1/rad²
  double stiffness_vel = 0.5;  // s²/rad²
  double action_cost = 1.0;    // 1/rad²
  double final_weight = 1.0;
};

// kInvalidInput for inconsistent dims/offsets or non-positive init_var/action_cost.
Status init_lqr_controller(const InitControllerConfig& config, LinearGaussianPolicy* out);

}  // namespace gpsplace::gps
