#pragma once
// BADMM's local linear-Gaussian fit of the CNN policy about one condition's samples (the
// "policy linearisation" π̂_t(u|x) = N(K̂_t x + k̂_t, Ŝ_t) that the trajectory step's KL term and
// multipliers use; Levine et al., "End-to-end training of deep visuomotor policies", sec. 4).
//
// Per time step t the N samples give pairs (x_{s,t}, μπ(o_{s,t})) — the state the runtime built
// and the CNN's mean action at that step's observation. N is small (4 per condition per
// iteration) against dX = 30, so the per-step joint Gaussian of z = [x; μπ] is a
// normal-inverse-Wishart posterior whose prior is the same Gaussian pooled over all time steps
// (mean μ0, covariance Σ0): with the per-step empirical mean z̄_t and scatter S_t (1/N),
//     μ_t = (N z̄_t + m μ0) / (N + m)
//     Σ_t = (n0 Σ0 + N S_t + (N m / (N + m)) (z̄_t − μ0)(z̄_t − μ0)ᵀ) / (N + n0)
// (m = prior_mean_strength, n0 = prior_pseudo_counts). Then, with Σ_xx += regularization · I on
// its diagonal only,
//     K̂_t = Σ_ux Σ_xx⁻¹ (Cholesky solve),  k̂_t = μ_u − K̂_t μ_x,
//     Ŝ_t = Σ_π + (Σ_uu − K̂_t Σ_xu)   (the network's covariance plus the fit's residual,
//                                      symmetrised; Cholesky-checked).
// Σ_π is the policy covariance (the inverse mean precision, policy_trainer.hpp).
#include <vector>

#include <Eigen/Core>

#include "gps/linear_gaussian_policy.hpp"
#include "gps/status.hpp"

namespace gpsplace::host {

struct PolicyLinearisationConfig {
  double prior_mean_strength = 1.0;   // m: pseudo-samples of the pooled mean
  double prior_pseudo_counts = 40.0;  // n0: pseudo-samples of the pooled covariance
  double regularization = 1e-6;       // on the diagonal of Σ_xx (units of x²)
};

// X[s]: rows ≥ T states of sample s (the GPS batch's T + 1 rows are fine); mean_actions[s]: T×dU
// CNN mean actions at steps 0..T−1. `out` gets `steps` ≥ T steps: steps beyond T copy step
// T − 1 (the GPS horizon's last state has no action; BADMM gives it no weight).
// kInvalidInput on mismatched sizes, kNotPositiveDefinite when Σ_xx or Ŝ_t cannot be factorised.
gps::Status fit_policy_linearisation(const std::vector<Eigen::MatrixXd>& X,
                                     const std::vector<Eigen::MatrixXd>& mean_actions,
                                     const Eigen::MatrixXd& policy_covariance,
                                     const PolicyLinearisationConfig& config, int steps,
                                     gps::LinearGaussianPolicy* out);

}  // namespace gpsplace::host
