#include "train/badmm_cost.hpp"

namespace gpsplace::host {

namespace {

// Adds scale · (−log q) of q = N(Gx + g, P⁻¹) (constants dropped) to one step's cost.
void add_gaussian_nll(const Eigen::MatrixXd& G, const Eigen::VectorXd& g, const Eigen::MatrixXd& P,
                      double scale, int dX, int dU, Eigen::MatrixXd* Cm, Eigen::VectorXd* cv, double* cc) {
  const Eigen::MatrixXd PG = P * G;
  const Eigen::VectorXd Pg = P * g;
  Cm->topLeftCorner(dX, dX) += scale * (G.transpose() * PG);
  Cm->topRightCorner(dX, dU) -= scale * PG.transpose();
  Cm->bottomLeftCorner(dU, dX) -= scale * PG;
  Cm->bottomRightCorner(dU, dU) += scale * P;
  cv->head(dX) += scale * (G.transpose() * Pg);
  cv->tail(dU) -= scale * Pg;
  *cc += scale * 0.5 * g.dot(Pg);
}

}  // namespace

BadmmPolicyTerms make_badmm_terms(int T, int dX, int dU, int action_steps, double initial_weight) {
  BadmmPolicyTerms terms;
  terms.policy_linearisation = gps::make_policy(T, dX, dU);
  terms.lambda_mean.assign(T, Eigen::VectorXd::Zero(dU));
  terms.lambda_gain.assign(T, Eigen::MatrixXd::Zero(dU, dX));
  terms.policy_weight = Eigen::VectorXd::Zero(T);
  for (int t = 0; t < action_steps && t < T; ++t) terms.policy_weight(t) = initial_weight;
  return terms;
}

gps::Status badmm_augmented_cost(const gps::QuadraticCost& task, const gps::LinearGaussianPolicy& previous,
                                 const BadmmPolicyTerms& terms, double eta, gps::QuadraticCost* out) {
  const int T = gps::horizon(task);
  const int dX = gps::state_dim(previous);
  const int dU = gps::action_dim(previous);
  const gps::LinearGaussianPolicy& pi = terms.policy_linearisation;
  if (out == nullptr || !(eta > 0.0) || gps::horizon(previous) != T || gps::horizon(pi) != T ||
      task.cc.size() != T || static_cast<int>(task.cv.size()) != T ||
      static_cast<int>(terms.lambda_mean.size()) != T || static_cast<int>(terms.lambda_gain.size()) != T ||
      terms.policy_weight.size() != T || gps::state_dim(pi) != dX || gps::action_dim(pi) != dU) {
    return gps::Status::kInvalidInput;
  }
  gps::QuadraticCost aug;
  aug.Cm.resize(T);
  aug.cv.resize(T);
  aug.cc.resize(T);
  for (int t = 0; t < T; ++t) {
    if (task.Cm[t].rows() != dX + dU || task.cv[t].size() != dX + dU) return gps::Status::kInvalidInput;
    const double nu = terms.policy_weight(t);
    if (!(nu >= 0.0)) return gps::Status::kInvalidInput;
    Eigen::MatrixXd Cm = task.Cm[t];
    Eigen::VectorXd cv = task.cv[t];
    double cc = task.cc(t);
    // Lagrange multipliers: λᵀu + uᵀΛx.
    cv.tail(dU) += terms.lambda_mean[t];
    Cm.bottomLeftCorner(dU, dX) += terms.lambda_gain[t];
    Cm.topRightCorner(dX, dU) += terms.lambda_gain[t].transpose();
    // Trust region to the previous controller and KL to the policy's linearisation.
    add_gaussian_nll(previous.K[t], previous.k[t], previous.inv_pol_covar[t], eta, dX, dU, &Cm, &cv, &cc);
    if (nu > 0.0) add_gaussian_nll(pi.K[t], pi.k[t], pi.inv_pol_covar[t], nu, dX, dU, &Cm, &cv, &cc);
    const double scale = 1.0 / (eta + nu);
    aug.Cm[t] = scale * Cm;
    aug.cv[t] = scale * cv;
    aug.cc(t) = scale * cc;
  }
  *out = std::move(aug);
  return gps::Status::kOk;
}

}  // namespace gpsplace::host
