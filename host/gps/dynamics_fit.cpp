#include "dynamics_fit.hpp"

#include <Eigen/Cholesky>

namespace gpsplace::gps {

Status condition_joint_gaussian(const Eigen::VectorXd& mu, const Eigen::MatrixXd& sigma, int dX,
                                int dU, double regularization, Eigen::MatrixXd* Fm,
                                Eigen::VectorXd* fv, Eigen::MatrixXd* dyn_covar) {
  const int it = dX + dU;
  if (Fm == nullptr || fv == nullptr || dyn_covar == nullptr || dX < 1 || dU < 1 ||
      mu.size() != it + dX || sigma.rows() != it + dX || sigma.cols() != it + dX ||
      !mu.allFinite() || !sigma.allFinite()) {
    return Status::kInvalidInput;
  }
  Eigen::MatrixXd s_in = sigma.topLeftCorner(it, it);
  s_in.diagonal().array() += regularization;
  Eigen::LLT<Eigen::MatrixXd> llt(s_in);
  if (llt.info() != Eigen::Success) return Status::kNotPositiveDefinite;
  // Fmᵀ = Σ_in⁻¹ Σ_[xu][x'].
  *Fm = llt.solve(sigma.topRightCorner(it, dX)).transpose();
  *fv = mu.tail(dX) - (*Fm) * mu.head(it);
  Eigen::MatrixXd c = sigma.bottomRightCorner(dX, dX) - (*Fm) * s_in * Fm->transpose();
  *dyn_covar = 0.5 * (c + c.transpose());
  return Status::kOk;
}

Status fit_dynamics(const SampleBatch& batch, const DynamicsPriorGmm* prior,
                    const DynamicsFitConfig& config, LinearGaussianDynamics* out) {
  if (out == nullptr || !is_valid_batch(batch) || horizon(batch) < 2) return Status::kInvalidInput;
  const int N = sample_count(batch);
  const int T = horizon(batch);
  const int dX = state_dim(batch);
  const int dU = action_dim(batch);
  const int D = dX + dU + dX;
  if (prior != nullptr && (!prior->fitted || prior->dX != dX || prior->dU != dU)) {
    return Status::kInvalidInput;
  }
  out->Fm.assign(T, Eigen::MatrixXd::Zero(dX, dX + dU));
  out->fv.assign(T, Eigen::VectorXd::Zero(dX));
  out->dyn_covar.assign(T, Eigen::MatrixXd::Zero(dX, dX));

  Eigen::MatrixXd tuples(N, D);
  for (int t = 0; t + 1 < T; ++t) {
    for (int n = 0; n < N; ++n) {
      tuples.row(n) << batch.X[n].row(t), batch.U[n].row(t), batch.X[n].row(t + 1);
    }
    const Eigen::VectorXd mean = tuples.colwise().mean().transpose();
    const Eigen::MatrixXd diff = tuples.rowwise() - mean.transpose();
    const Eigen::MatrixXd scatter = diff.transpose() * diff / static_cast<double>(N);
    Eigen::VectorXd mu = mean;
    Eigen::MatrixXd sigma = scatter;
    if (prior != nullptr) {
      NiwPrior niw;
      const Status s = evaluate_dynamics_prior(*prior, tuples, &niw);
      if (s != Status::kOk) return s;
      const double n = static_cast<double>(N);
      const Eigen::VectorXd delta = mean - niw.mu0;
      mu = (niw.m * niw.mu0 + n * mean) / (niw.m + n);
      sigma = (niw.Phi + n * scatter + (n * niw.m / (n + niw.m)) * delta * delta.transpose()) /
              (n + niw.n0);
    }
    const Status s = condition_joint_gaussian(mu, sigma, dX, dU, config.regularization, &out->Fm[t],
                                              &out->fv[t], &out->dyn_covar[t]);
    if (s != Status::kOk) return s;
  }
  out->Fm[T - 1] = out->Fm[T - 2];
  out->fv[T - 1] = out->fv[T - 2];
  out->dyn_covar[T - 1] = out->dyn_covar[T - 2];

  Eigen::MatrixXd x0(N, dX);
  for (int n = 0; n < N; ++n) x0.row(n) = batch.X[n].row(0);
  out->x0mu = x0.colwise().mean().transpose();
  const Eigen::MatrixXd d0 = x0.rowwise() - out->x0mu.transpose();
  out->x0sigma = d0.transpose() * d0 / static_cast<double>(N);
  out->x0sigma.diagonal().array() += config.initial_state_var;
  return Status::kOk;
}

}  // namespace gpsplace::gps
