#pragma once
// Time-varying linear-Gaussian controller (paper eq. 4): u_t ~ N(K_t x_t + k_t, pol_covar_t).
// (On the arm, eq. 6 adds θ_t to u_t; that is the plant's business, not the controller's.)
#include <vector>

#include <Eigen/Core>

#include "status.hpp"

namespace gpsplace::gps {

struct LinearGaussianPolicy {
  std::vector<Eigen::MatrixXd> K;               // T entries of dU×dX
  std::vector<Eigen::VectorXd> k;               // T entries of dU
  std::vector<Eigen::MatrixXd> pol_covar;       // T entries of dU×dU, symmetric PD
  std::vector<Eigen::MatrixXd> chol_pol_covar;  // lower L with pol_covar = L Lᵀ (noise u = μ + L ε)
  std::vector<Eigen::MatrixXd> inv_pol_covar;   // pol_covar⁻¹ (the precision)
};

inline int horizon(const LinearGaussianPolicy& p) { return static_cast<int>(p.K.size()); }
inline int state_dim(const LinearGaussianPolicy& p) {
  return p.K.empty() ? 0 : static_cast<int>(p.K[0].cols());
}
inline int action_dim(const LinearGaussianPolicy& p) {
  return p.K.empty() ? 0 : static_cast<int>(p.K[0].rows());
}

// T steps of zero gains and identity covariance.
LinearGaussianPolicy make_policy(int T, int dX, int dU);

// Steps from..T−1 become copies of step from − 1 (gains, offset, covariance and its factors):
// a horizon's tail that has no data of its own. Nothing happens for from < 1 or from ≥ T.
void repeat_last_step(int from, LinearGaussianPolicy* policy);

// Sets step t's covariance from a precision Λ (symmetrised): inv_pol_covar = Λ,
// pol_covar = Λ⁻¹ (from the Cholesky of Λ), chol_pol_covar = chol(pol_covar).
// kNotPositiveDefinite if either factorisation fails; the policy is then unchanged.
Status set_policy_precision(int t, const Eigen::MatrixXd& precision, LinearGaussianPolicy* policy);

// Sets step t's covariance Σ (symmetrised) and derives its Cholesky factor and inverse.
Status set_policy_covariance(int t, const Eigen::MatrixXd& covariance, LinearGaussianPolicy* policy);

}  // namespace gpsplace::gps
