#pragma once
// LQG backward pass (paper eqs. 3–5) on a generic per-step quadratic cost, and the
// KL-augmented ("max-entropy") cost that turns it into the trust-region step of GPS.
//
// Recursion over y_t = [x_t; u_t] with dynamics x_{t+1} = Fm_t y_t + fv_t (+ noise, which only
// adds constants) and cost ½ yᵀ Cm_t y + yᵀ cv_t, from V_T = 0:
//     Q_t  = Cm_t + Fm_tᵀ V_{t+1} Fm_t                 (Q_yy, t < T−1; Cm only at t = T−1)
//     q_t  = cv_t + Fm_tᵀ (v_{t+1} + V_{t+1} fv_t)
//     K_t  = −Quu⁻¹ Qux,  k_t = −Quu⁻¹ qu              (eq. 5, Cholesky solves)
//     V_t  = Qxx + Qxu K_t,  v_t = qx + Qxu k_t        (eq. 3, symmetrised)
// and the controller's covariance is Quu⁻¹ (eq. 4): the maximum-entropy solution of
// min E[Σ c̃] − H(p), which is what the KL-constrained problem reduces to (see
// kl_augmented_cost). If a Quu is not positive definite the pass stops with
// kNotPositiveDefinite and records the step; the caller raises η and retries.
#include <vector>

#include <Eigen/Core>

#include "linear_gaussian_dynamics.hpp"
#include "linear_gaussian_policy.hpp"
#include "quadratic_cost.hpp"
#include "status.hpp"

namespace gpsplace::gps {

struct LqgBackwardResult {
  LinearGaussianPolicy policy;
  // Per step: Quu (dU×dU) — the new controller's precision, which is already divided by η when
  // the cost came from kl_augmented_cost; CNN training weights its loss by it (paper eq. 11).
  std::vector<Eigen::MatrixXd> Quu;
  std::vector<Eigen::MatrixXd> Qux;  // dU×dX
  std::vector<Eigen::VectorXd> qu;   // dU
  std::vector<Eigen::MatrixXd> Vxx;  // dX×dX value Hessian at t
  std::vector<Eigen::VectorXd> Vx;   // dX value gradient at t
  int failed_step = -1;              // the step whose Quu was not PD, or −1
};

// Runs the recursion. kInvalidInput on mismatched dims, kNotPositiveDefinite as above.
Status lqg_backward(const LinearGaussianDynamics& dynamics, const QuadraticCost& cost,
                    LqgBackwardResult* out);

// The cost of the Lagrangian of  min E_p[Σ c] s.t. KL(p ‖ p̄) ≤ ε, divided by η (> 0):
//     E_p[Σ c/η − log p̄(u|x)] − H(p).
// With p̄(u|x) = N(K̄x + k̄, P⁻¹), −log p̄ = ½ (u − K̄x − k̄)ᵀ P (u − K̄x − k̄) + const, so per step
//     Cm' = Cm/η + [K̄ᵀPK̄  −K̄ᵀP; −PK̄  P],   cv' = cv/η + [K̄ᵀPk̄; −Pk̄],   cc' = cc/η + ½ k̄ᵀPk̄
// (the normalising constant ½ log|2πP⁻¹| is dropped; it does not change the controller).
Status kl_augmented_cost(const QuadraticCost& cost, const LinearGaussianPolicy& previous, double eta,
                         QuadraticCost* out);

}  // namespace gpsplace::gps
