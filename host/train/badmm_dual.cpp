#include "train/badmm_dual.hpp"

#include <algorithm>

#include <Eigen/Cholesky>

namespace gpsplace::host {

void update_badmm_multipliers(const gps::LinearGaussianPolicy& controller,
                              const std::vector<Eigen::MatrixXd>& precision,
                              const std::vector<Eigen::MatrixXd>& X,
                              const std::vector<Eigen::MatrixXd>& policy_mean, int action_steps,
                              const BadmmDualConfig& config, BadmmPolicyTerms* terms) {
  const int N = static_cast<int>(X.size());
  if (N == 0) return;
  for (int t = 0; t < action_steps; ++t) {
    Eigen::VectorXd mismatch = Eigen::VectorXd::Zero(controller.k[t].size());
    for (int s = 0; s < N; ++s) {
      mismatch += controller.K[t] * X[s].row(t).transpose() + controller.k[t] - policy_mean[s].row(t).transpose();
    }
    mismatch /= static_cast<double>(N);
    const double nu = terms->policy_weight(t);
    terms->lambda_mean[t] += config.policy_dual_rate * nu * (precision[t] * mismatch);
    if (config.policy_dual_rate_gain != 0.0) {
      terms->lambda_gain[t] += config.policy_dual_rate_gain * nu *
                               (precision[t] * (controller.K[t] - terms->policy_linearisation.K[t]));
    }
  }
}

void update_policy_weights(const Eigen::VectorXd& kl_per_step, int iteration, int action_steps,
                           const BadmmDualConfig& config, BadmmPolicyTerms* terms) {
  const std::vector<double>& sched = config.lg_step_schedule;
  const double lg_step = sched.empty() ? 0.0 : sched[std::min<size_t>(iteration, sched.size() - 1)];
  for (int t = 0; t < action_steps && t < kl_per_step.size(); ++t) {
    const double w = terms->policy_weight(t) + lg_step * kl_per_step(t);
    terms->policy_weight(t) = std::clamp(w, 0.0, config.max_weight);
  }
}

Eigen::VectorXd badmm_policy_target(const Eigen::VectorXd& controller_mean, const Eigen::MatrixXd& precision,
                                    const Eigen::VectorXd& lambda, double policy_weight) {
  if (!(policy_weight > 0.0) || lambda.isZero(0.0)) return controller_mean;
  const Eigen::LLT<Eigen::MatrixXd> llt(policy_weight * precision);
  if (llt.info() != Eigen::Success) return controller_mean;
  return controller_mean + llt.solve(lambda);
}

Eigen::VectorXd executable_policy_target(const Eigen::VectorXd& controller_mean, const Eigen::MatrixXd& precision,
                                         const Eigen::VectorXd& lambda, double policy_weight,
                                         const Eigen::VectorXd& max_increment) {
  return badmm_policy_target(controller_mean, precision, lambda, policy_weight)
      .cwiseMax(-max_increment)
      .cwiseMin(max_increment);
}

}  // namespace gpsplace::host
