#include "lqg_backward.hpp"

#include <Eigen/Cholesky>

namespace gpsplace::gps {

Status lqg_backward(const LinearGaussianDynamics& dynamics, const QuadraticCost& cost,
                    LqgBackwardResult* out) {
  const int T = horizon(dynamics);
  const int dX = state_dim(dynamics);
  const int dU = action_dim(dynamics);
  const int dY = dX + dU;
  if (out == nullptr || T < 1 || dU < 1 || horizon(cost) != T || cost.cv.size() != cost.Cm.size() ||
      static_cast<int>(dynamics.fv.size()) != T) {
    return Status::kInvalidInput;
  }
  for (int t = 0; t < T; ++t) {
    if (cost.Cm[t].rows() != dY || cost.Cm[t].cols() != dY || cost.cv[t].size() != dY ||
        dynamics.Fm[t].rows() != dX || dynamics.Fm[t].cols() != dY || dynamics.fv[t].size() != dX ||
        !cost.Cm[t].allFinite() || !cost.cv[t].allFinite()) {
      return Status::kInvalidInput;
    }
  }
  out->policy = make_policy(T, dX, dU);
  out->Quu.assign(T, Eigen::MatrixXd::Zero(dU, dU));
  out->Qux.assign(T, Eigen::MatrixXd::Zero(dU, dX));
  out->qu.assign(T, Eigen::VectorXd::Zero(dU));
  out->Vxx.assign(T, Eigen::MatrixXd::Zero(dX, dX));
  out->Vx.assign(T, Eigen::VectorXd::Zero(dX));
  out->failed_step = -1;

  Eigen::MatrixXd Q(dY, dY);
  Eigen::VectorXd q(dY);
  for (int t = T - 1; t >= 0; --t) {
    Q = cost.Cm[t];
    q = cost.cv[t];
    if (t < T - 1) {
      const Eigen::MatrixXd& F = dynamics.Fm[t];
      const Eigen::MatrixXd& V = out->Vxx[t + 1];
      Q.noalias() += F.transpose() * V * F;
      q.noalias() += F.transpose() * (out->Vx[t + 1] + V * dynamics.fv[t]);
    }
    Q = 0.5 * (Q + Q.transpose());
    const Eigen::MatrixXd Quu = Q.bottomRightCorner(dU, dU);
    const Eigen::MatrixXd Qux = Q.bottomLeftCorner(dU, dX);
    const Eigen::VectorXd qu = q.tail(dU);
    Eigen::LLT<Eigen::MatrixXd> llt(Quu);
    if (llt.info() != Eigen::Success) {
      out->failed_step = t;
      return Status::kNotPositiveDefinite;
    }
    const Status s = set_policy_precision(t, Quu, &out->policy);
    if (s != Status::kOk) {
      out->failed_step = t;
      return s;
    }
    out->policy.K[t] = -llt.solve(Qux);
    out->policy.k[t] = -llt.solve(qu);
    out->Quu[t] = Quu;
    out->Qux[t] = Qux;
    out->qu[t] = qu;
    const Eigen::MatrixXd Vxx = Q.topLeftCorner(dX, dX) + Qux.transpose() * out->policy.K[t];
    out->Vxx[t] = 0.5 * (Vxx + Vxx.transpose());
    out->Vx[t] = q.head(dX) + Qux.transpose() * out->policy.k[t];
  }
  return Status::kOk;
}

Status kl_augmented_cost(const QuadraticCost& cost, const LinearGaussianPolicy& previous, double eta,
                         QuadraticCost* out) {
  const int T = horizon(cost);
  const int dX = state_dim(previous);
  const int dU = action_dim(previous);
  if (out == nullptr || !(eta > 0.0) || horizon(previous) != T || cost.cc.size() != T ||
      static_cast<int>(cost.cv.size()) != T || static_cast<int>(previous.inv_pol_covar.size()) != T) {
    return Status::kInvalidInput;
  }
  QuadraticCost aug;
  aug.Cm.resize(T);
  aug.cv.resize(T);
  aug.cc.resize(T);
  for (int t = 0; t < T; ++t) {
    if (cost.Cm[t].rows() != dX + dU || cost.cv[t].size() != dX + dU) return Status::kInvalidInput;
    const Eigen::MatrixXd& P = previous.inv_pol_covar[t];
    const Eigen::MatrixXd& K = previous.K[t];
    const Eigen::VectorXd& k = previous.k[t];
    const Eigen::MatrixXd PK = P * K;
    const Eigen::VectorXd Pk = P * k;
    aug.Cm[t] = cost.Cm[t] / eta;
    aug.Cm[t].topLeftCorner(dX, dX) += K.transpose() * PK;
    aug.Cm[t].topRightCorner(dX, dU) -= PK.transpose();
    aug.Cm[t].bottomLeftCorner(dU, dX) -= PK;
    aug.Cm[t].bottomRightCorner(dU, dU) += P;
    aug.cv[t] = cost.cv[t] / eta;
    aug.cv[t].head(dX) += K.transpose() * Pk;
    aug.cv[t].tail(dU) -= Pk;
    aug.cc(t) = cost.cc(t) / eta + 0.5 * k.dot(Pk);
  }
  *out = std::move(aug);
  return Status::kOk;
}

}  // namespace gpsplace::gps
