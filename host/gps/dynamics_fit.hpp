#pragma once
// Per-time-step fit of linear-Gaussian dynamics from samples, optionally with the GMM prior.
//
// For t = 0..T−2 the N sample tuples y = (x_t, u_t, x_{t+1}) give a mean ȳ and scatter
// S = (1/N) Σ (y − ȳ)(y − ȳ)ᵀ. With a prior (NiwPrior from evaluate_dynamics_prior) the joint
// Gaussian is the NIW posterior (see NiwPrior); without, it is (ȳ, S). Then
//     Σ_[xu][xu] += regularization · I          (diagonal of the [x;u] block only)
//     Fm_t = Σ_[x'][xu] Σ_[xu][xu]⁻¹            (Cholesky solve, no explicit inverse)
//     fv_t = μ_[x'] − Fm_t μ_[xu]
//     dyn_covar_t = Σ_[x'][x'] − Fm_t Σ_[xu][xu] Fm_tᵀ   (symmetrised)
// The last step t = T−1 has no successor state in the samples: its dynamics are a copy of
// step T−2 (they only matter to a forward pass that looks beyond the horizon).
//
// Initial state: x0mu = mean of the first states, x0sigma = their (1/N) covariance plus
// initial_state_var · I on the diagonal, so x0sigma is positive definite even for N = 1.
#include "dynamics_prior_gmm.hpp"
#include "linear_gaussian_dynamics.hpp"
#include "sample_batch.hpp"
#include "status.hpp"

namespace gpsplace::gps {

struct DynamicsFitConfig {
  double regularization = 1e-6;     // added to the diagonal of Σ_[xu][xu], units of x², u²
  double initial_state_var = 1e-6;  // diagonal floor of x0sigma, units of x²
};

// Fits `out` from the batch (T ≥ 2). `prior` may be null (no prior) or a fitted prior with the
// batch's dims. Returns kInvalidInput for a bad batch or mismatched prior, kNotPositiveDefinite
// if a regularised [x;u] block cannot be factorised.
Status fit_dynamics(const SampleBatch& batch, const DynamicsPriorGmm* prior,
                    const DynamicsFitConfig& config, LinearGaussianDynamics* out);

// Conditions a joint Gaussian N(mu, sigma) over (x, u, x') on [x; u], with the regulariser
// above: the building block of fit_dynamics, public for tests and for reading off the
// conditional of a prior.
Status condition_joint_gaussian(const Eigen::VectorXd& mu, const Eigen::MatrixXd& sigma, int dX,
                                int dU, double regularization, Eigen::MatrixXd* Fm,
                                Eigen::VectorXd* fv, Eigen::MatrixXd* dyn_covar);

}  // namespace gpsplace::gps
