#include "lqg_forward.hpp"

namespace gpsplace::gps {

Status lqg_forward(const LinearGaussianDynamics& dynamics, const LinearGaussianPolicy& policy,
                   TrajectoryDistribution* out) {
  const int T = horizon(dynamics);
  const int dX = state_dim(dynamics);
  const int dU = action_dim(dynamics);
  if (out == nullptr || T < 1 || horizon(policy) != T || state_dim(policy) != dX ||
      action_dim(policy) != dU || dynamics.x0mu.size() != dX || dynamics.x0sigma.rows() != dX ||
      dynamics.x0sigma.cols() != dX || static_cast<int>(dynamics.dyn_covar.size()) != T) {
    return Status::kInvalidInput;
  }
  out->mu.assign(T, Eigen::VectorXd::Zero(dX + dU));
  out->sigma.assign(T, Eigen::MatrixXd::Zero(dX + dU, dX + dU));
  Eigen::VectorXd mux = dynamics.x0mu;
  Eigen::MatrixXd sigx = dynamics.x0sigma;
  for (int t = 0; t < T; ++t) {
    const Eigen::MatrixXd& K = policy.K[t];
    const Eigen::MatrixXd KS = K * sigx;
    Eigen::VectorXd& mu = out->mu[t];
    Eigen::MatrixXd& sig = out->sigma[t];
    mu << mux, K * mux + policy.k[t];
    sig.topLeftCorner(dX, dX) = sigx;
    sig.bottomLeftCorner(dU, dX) = KS;
    sig.topRightCorner(dX, dU) = KS.transpose();
    sig.bottomRightCorner(dU, dU) = KS * K.transpose() + policy.pol_covar[t];
    sig = 0.5 * (sig + sig.transpose());
    if (t < T - 1) {
      const Eigen::MatrixXd& F = dynamics.Fm[t];
      mux = F * mu + dynamics.fv[t];
      sigx = F * sig * F.transpose() + dynamics.dyn_covar[t];
      sigx = 0.5 * (sigx + sigx.transpose());
    }
  }
  return Status::kOk;
}

Status expected_trajectory_cost(const LinearGaussianDynamics& dynamics,
                                const LinearGaussianPolicy& policy, const QuadraticCost& cost,
                                Eigen::VectorXd* per_step) {
  const int dY = state_dim(dynamics) + action_dim(dynamics);
  if (per_step == nullptr || horizon(cost) != horizon(dynamics) ||
      static_cast<int>(cost.cv.size()) != horizon(cost) || cost.cc.size() != horizon(cost)) {
    return Status::kInvalidInput;
  }
  for (int t = 0; t < horizon(cost); ++t) {
    if (cost.Cm[t].rows() != dY || cost.Cm[t].cols() != dY || cost.cv[t].size() != dY) {
      return Status::kInvalidInput;
    }
  }
  TrajectoryDistribution traj;
  const Status s = lqg_forward(dynamics, policy, &traj);
  if (s != Status::kOk) return s;
  *per_step = expected_quadratic_cost(cost, traj.mu, traj.sigma);
  return Status::kOk;
}

}  // namespace gpsplace::gps
