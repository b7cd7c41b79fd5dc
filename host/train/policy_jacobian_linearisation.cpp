#include "train/policy_jacobian_linearisation.hpp"

namespace gpsplace::host {

gps::Status fit_policy_jacobian_linearisation(const cnn::CnnPolicyNet& net, const ConditionObservations& samples,
                                              int state_inputs, const Eigen::MatrixXd& policy_covariance, int steps,
                                              gps::LinearGaussianPolicy* out) {
  const cnn::CnnArchitecture& arch = net.architecture();
  const int T = samples.steps;
  const size_t N = samples.X.size();
  const int J = static_cast<int>(arch.joint_dim);
  const int dU = static_cast<int>(arch.action_dim);
  const size_t count = N * static_cast<size_t>(T);
  if (out == nullptr || T < 1 || N == 0 || steps < T || samples.images.size() != count * arch.image_bytes() ||
      samples.joint_info.size() != count * static_cast<size_t>(J) || policy_covariance.rows() != dU ||
      policy_covariance.cols() != dU) {
    return gps::Status::kInvalidInput;
  }
  const int dX = static_cast<int>(samples.X[0].cols());
  if (state_inputs < 0 || state_inputs > J || state_inputs > dX) return gps::Status::kInvalidInput;
  for (const Eigen::MatrixXd& x : samples.X) {
    if (x.rows() < T || x.cols() != dX) return gps::Status::kInvalidInput;
  }
  const std::vector<float>& joint_std = net.normalisation().joint_std;
  if (static_cast<int>(joint_std.size()) != J) return gps::Status::kInvalidInput;

  const std::vector<float> mean = net.forward(samples.images.data(), samples.joint_info.data(), count);
  // jacobian[i] (count × dU): ∂μπ/∂x_i at every observation.
  std::vector<std::vector<float>> jacobian(static_cast<size_t>(state_inputs));
  std::vector<float> shifted = samples.joint_info;
  for (int i = 0; i < state_inputs; ++i) {
    const float h = 0.01f * joint_std[static_cast<size_t>(i)];
    auto at = [&](float delta) {
      for (size_t c = 0; c < count; ++c) {
        shifted[c * J + i] = samples.joint_info[c * J + i] + delta;
      }
      std::vector<float> y = net.forward(samples.images.data(), shifted.data(), count);
      for (size_t c = 0; c < count; ++c) shifted[c * J + i] = samples.joint_info[c * J + i];
      return y;
    };
    const std::vector<float> plus = at(h), minus = at(-h);
    // The step actually taken in float, so that the quotient divides by what moved the input.
    std::vector<float>& column = jacobian[static_cast<size_t>(i)];
    column.resize(count * static_cast<size_t>(dU));
    for (size_t c = 0; c < count; ++c) {
      const float x = samples.joint_info[c * J + i];
      const double step = static_cast<double>(x + h) - static_cast<double>(x - h);
      for (int u = 0; u < dU; ++u) {
        const size_t k = c * dU + u;
        column[k] = static_cast<float>((static_cast<double>(plus[k]) - minus[k]) / step);
      }
    }
  }

  gps::LinearGaussianPolicy pol = gps::make_policy(steps, dX, dU);
  for (int t = 0; t < T; ++t) {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(dU, dX);
    for (size_t s = 0; s < N; ++s) {
      const size_t c = s * T + static_cast<size_t>(t);
      for (int i = 0; i < state_inputs; ++i)
        for (int u = 0; u < dU; ++u) K(u, i) += jacobian[static_cast<size_t>(i)][c * dU + u];
    }
    K /= static_cast<double>(N);
    std::vector<Eigen::VectorXd> offset(N);
    Eigen::VectorXd k = Eigen::VectorXd::Zero(dU);
    for (size_t s = 0; s < N; ++s) {
      const size_t c = s * T + static_cast<size_t>(t);
      Eigen::VectorXd mu(dU);
      for (int u = 0; u < dU; ++u) mu(u) = mean[c * dU + u];
      offset[s] = mu - K * samples.X[s].row(t).transpose();
      k += offset[s];
    }
    k /= static_cast<double>(N);
    Eigen::MatrixXd residual = Eigen::MatrixXd::Zero(dU, dU);
    for (size_t s = 0; s < N; ++s) residual += (offset[s] - k) * (offset[s] - k).transpose();
    residual /= static_cast<double>(N);
    pol.K[t] = K;
    pol.k[t] = k;
    const gps::Status st = gps::set_policy_covariance(t, policy_covariance + residual, &pol);
    if (st != gps::Status::kOk) return st;
  }
  gps::repeat_last_step(T, &pol);
  *out = std::move(pol);
  return gps::Status::kOk;
}

}  // namespace gpsplace::host
