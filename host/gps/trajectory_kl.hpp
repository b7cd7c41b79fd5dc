#pragma once
// KL divergence between the trajectory distributions of two linear-Gaussian controllers that
// share dynamics, as an expectation under the new one:
//     KL(p ‖ p̄) = Σ_t E_{x_t ~ p}[ KL(N(K x + k, Σ) ‖ N(K̄ x + k̄, Σ̄)) ]
// (the dynamics factors cancel). With δK = K − K̄, δ̄ = δK μx + k − k̄, P̄ = Σ̄⁻¹, per step
//     KL_t = ½ [ tr(P̄ Σ) − dU + δ̄ᵀ P̄ δ̄ + tr(δKᵀ P̄ δK Σx) + log|Σ̄| − log|Σ| ],
// the log-determinants taken from the Cholesky factors (2 Σ log L_ii).
#include <Eigen/Core>

#include "linear_gaussian_policy.hpp"
#include "lqg_forward.hpp"
#include "status.hpp"

namespace gpsplace::gps {

// `trajectory` is the forward pass of `policy` (only its state marginals are used).
// per_step (T) receives KL_t; their sum is the trajectory KL.
Status trajectory_kl(const TrajectoryDistribution& trajectory, const LinearGaussianPolicy& policy,
                     const LinearGaussianPolicy& previous, Eigen::VectorXd* per_step);

}  // namespace gpsplace::gps
