#include "linear_gaussian_policy.hpp"

#include <Eigen/Cholesky>

namespace gpsplace::gps {

LinearGaussianPolicy make_policy(int T, int dX, int dU) {
  LinearGaussianPolicy p;
  p.K.assign(T, Eigen::MatrixXd::Zero(dU, dX));
  p.k.assign(T, Eigen::VectorXd::Zero(dU));
  p.pol_covar.assign(T, Eigen::MatrixXd::Identity(dU, dU));
  p.chol_pol_covar.assign(T, Eigen::MatrixXd::Identity(dU, dU));
  p.inv_pol_covar.assign(T, Eigen::MatrixXd::Identity(dU, dU));
  return p;
}

void repeat_last_step(int from, LinearGaussianPolicy* policy) {
  if (policy == nullptr || from < 1) return;
  LinearGaussianPolicy& p = *policy;
  for (int t = from; t < horizon(p); ++t) {
    p.K[t] = p.K[from - 1];
    p.k[t] = p.k[from - 1];
    p.pol_covar[t] = p.pol_covar[from - 1];
    p.chol_pol_covar[t] = p.chol_pol_covar[from - 1];
    p.inv_pol_covar[t] = p.inv_pol_covar[from - 1];
  }
}

namespace {

bool step_in_range(int t, const LinearGaussianPolicy* policy, Eigen::Index n, const Eigen::MatrixXd& m) {
  return policy != nullptr && t >= 0 && t < horizon(*policy) && m.rows() == n && m.cols() == n &&
         m.allFinite() && static_cast<int>(policy->pol_covar.size()) == horizon(*policy) &&
         static_cast<int>(policy->chol_pol_covar.size()) == horizon(*policy) &&
         static_cast<int>(policy->inv_pol_covar.size()) == horizon(*policy);
}

}  // namespace

Status set_policy_precision(int t, const Eigen::MatrixXd& precision, LinearGaussianPolicy* policy) {
  if (!step_in_range(t, policy, action_dim(*policy), precision)) return Status::kInvalidInput;
  const Eigen::MatrixXd lambda = 0.5 * (precision + precision.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt(lambda);
  if (llt.info() != Eigen::Success) return Status::kNotPositiveDefinite;
  Eigen::MatrixXd sigma = llt.solve(Eigen::MatrixXd::Identity(lambda.rows(), lambda.cols()));
  sigma = 0.5 * (sigma + sigma.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt_sigma(sigma);
  if (llt_sigma.info() != Eigen::Success) return Status::kNotPositiveDefinite;
  policy->inv_pol_covar[t] = lambda;
  policy->pol_covar[t] = sigma;
  policy->chol_pol_covar[t] = llt_sigma.matrixL();
  return Status::kOk;
}

Status set_policy_covariance(int t, const Eigen::MatrixXd& covariance, LinearGaussianPolicy* policy) {
  if (!step_in_range(t, policy, action_dim(*policy), covariance)) return Status::kInvalidInput;
  const Eigen::MatrixXd sigma = 0.5 * (covariance + covariance.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt(sigma);
  if (llt.info() != Eigen::Success) return Status::kNotPositiveDefinite;
  Eigen::MatrixXd lambda = llt.solve(Eigen::MatrixXd::Identity(sigma.rows(), sigma.cols()));
  policy->pol_covar[t] = sigma;
  policy->chol_pol_covar[t] = llt.matrixL();
  policy->inv_pol_covar[t] = 0.5 * (lambda + lambda.transpose());
  return Status::kOk;
}

}  // namespace gpsplace::gps
