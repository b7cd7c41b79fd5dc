#include "trajectory_kl.hpp"

namespace gpsplace::gps {

Status trajectory_kl(const TrajectoryDistribution& trajectory, const LinearGaussianPolicy& policy,
                     const LinearGaussianPolicy& previous, Eigen::VectorXd* per_step) {
  const int T = horizon(policy);
  const int dX = state_dim(policy);
  const int dU = action_dim(policy);
  if (per_step == nullptr || T < 1 || horizon(previous) != T || state_dim(previous) != dX ||
      action_dim(previous) != dU || static_cast<int>(trajectory.mu.size()) != T ||
      static_cast<int>(trajectory.sigma.size()) != T) {
    return Status::kInvalidInput;
  }
  per_step->resize(T);
  for (int t = 0; t < T; ++t) {
    if (trajectory.mu[t].size() != dX + dU) return Status::kInvalidInput;
    const Eigen::VectorXd mux = trajectory.mu[t].head(dX);
    const Eigen::MatrixXd sigx = trajectory.sigma[t].topLeftCorner(dX, dX);
    const Eigen::MatrixXd& Pbar = previous.inv_pol_covar[t];
    const Eigen::MatrixXd dK = policy.K[t] - previous.K[t];
    const Eigen::VectorXd dmean = dK * mux + policy.k[t] - previous.k[t];
    const double log_det_new = 2.0 * policy.chol_pol_covar[t].diagonal().array().log().sum();
    const double log_det_prev = 2.0 * previous.chol_pol_covar[t].diagonal().array().log().sum();
    const double trace_cov = Pbar.cwiseProduct(policy.pol_covar[t]).sum();
    const double trace_gain = (dK.transpose() * Pbar * dK).cwiseProduct(sigx).sum();
    const double kl = 0.5 * (trace_cov - dU + dmean.dot(Pbar * dmean) + trace_gain + log_det_prev -
                             log_det_new);
    // Exact arithmetic gives KL_t ≥ 0; clamp rounding below zero.
    (*per_step)(t) = kl > 0.0 ? kl : 0.0;
  }
  return Status::kOk;
}

}  // namespace gpsplace::gps
