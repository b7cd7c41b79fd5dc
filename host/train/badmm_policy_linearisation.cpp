#include "train/badmm_policy_linearisation.hpp"

#include <Eigen/Cholesky>

namespace gpsplace::host {

gps::Status fit_policy_linearisation(const std::vector<Eigen::MatrixXd>& X,
                                     const std::vector<Eigen::MatrixXd>& mean_actions,
                                     const Eigen::MatrixXd& policy_covariance,
                                     const PolicyLinearisationConfig& config, int steps,
                                     gps::LinearGaussianPolicy* out) {
  const int N = static_cast<int>(X.size());
  if (out == nullptr || N == 0 || static_cast<int>(mean_actions.size()) != N) return gps::Status::kInvalidInput;
  const int T = static_cast<int>(mean_actions[0].rows());
  const int dU = static_cast<int>(mean_actions[0].cols());
  const int dX = static_cast<int>(X[0].cols());
  if (T < 1 || dU < 1 || dX < 1 || steps < T || policy_covariance.rows() != dU ||
      policy_covariance.cols() != dU || !(config.prior_pseudo_counts >= 0.0) ||
      !(config.prior_mean_strength >= 0.0)) {
    return gps::Status::kInvalidInput;
  }
  for (int s = 0; s < N; ++s) {
    if (X[s].rows() < T || X[s].cols() != dX || mean_actions[s].rows() != T || mean_actions[s].cols() != dU ||
        !X[s].topRows(T).allFinite() || !mean_actions[s].allFinite()) {
      return gps::Status::kInvalidInput;
    }
  }
  const int D = dX + dU;
  auto z_of = [&](int s, int t) {
    Eigen::VectorXd z(D);
    z << X[s].row(t).transpose(), mean_actions[s].row(t).transpose();
    return z;
  };
  // Pooled prior over every (sample, step).
  Eigen::VectorXd mu0 = Eigen::VectorXd::Zero(D);
  for (int s = 0; s < N; ++s)
    for (int t = 0; t < T; ++t) mu0 += z_of(s, t);
  mu0 /= static_cast<double>(N * T);
  Eigen::MatrixXd sigma0 = Eigen::MatrixXd::Zero(D, D);
  for (int s = 0; s < N; ++s)
    for (int t = 0; t < T; ++t) {
      const Eigen::VectorXd d = z_of(s, t) - mu0;
      sigma0 += d * d.transpose();
    }
  sigma0 /= static_cast<double>(N * T);

  const double m = config.prior_mean_strength, n0 = config.prior_pseudo_counts;
  gps::LinearGaussianPolicy pol = gps::make_policy(steps, dX, dU);
  for (int t = 0; t < T; ++t) {
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(D);
    for (int s = 0; s < N; ++s) mean += z_of(s, t);
    mean /= static_cast<double>(N);
    Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(D, D);
    for (int s = 0; s < N; ++s) {
      const Eigen::VectorXd d = z_of(s, t) - mean;
      scatter += d * d.transpose();
    }
    scatter /= static_cast<double>(N);
    const Eigen::VectorXd dm = mean - mu0;
    const Eigen::VectorXd mu = (N * mean + m * mu0) / (N + m);
    Eigen::MatrixXd sigma = (n0 * sigma0 + N * scatter + (N * m / (N + m)) * dm * dm.transpose()) / (N + n0);
    sigma = 0.5 * (sigma + sigma.transpose());

    Eigen::MatrixXd sxx = sigma.topLeftCorner(dX, dX);
    sxx.diagonal().array() += config.regularization;
    const Eigen::LLT<Eigen::MatrixXd> llt(sxx);
    if (llt.info() != Eigen::Success) return gps::Status::kNotPositiveDefinite;
    const Eigen::MatrixXd K = llt.solve(sigma.topRightCorner(dX, dU)).transpose();  // Σ_ux Σ_xx⁻¹
    pol.K[t] = K;
    pol.k[t] = mu.tail(dU) - K * mu.head(dX);
    Eigen::MatrixXd residual = sigma.bottomRightCorner(dU, dU) - K * sigma.topRightCorner(dX, dU);
    residual = 0.5 * (residual + residual.transpose());
    const Eigen::MatrixXd cov = policy_covariance + residual;
    const gps::Status st = gps::set_policy_covariance(t, cov, &pol);
    if (st != gps::Status::kOk) return st;
  }
  gps::repeat_last_step(T, &pol);
  *out = std::move(pol);
  return gps::Status::kOk;
}

}  // namespace gpsplace::host
