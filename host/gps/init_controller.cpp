#include "init_controller.hpp"

#include "linear_gaussian_dynamics.hpp"
#include "lqg_backward.hpp"
#include "quadratic_cost.hpp"

namespace gpsplace::gps {
namespace {

bool range_ok(int offset, int width, int dX) { return offset >= 0 && offset + width <= dX; }

}  // namespace

Status init_lqr_controller(const InitControllerConfig& config, LinearGaussianPolicy* out) {
  const int dX = static_cast<int>(config.x0.size());
  const int dU = config.dU;
  const int T = config.T;
  const int P = static_cast<int>(config.point_offsets.size());
  if (out == nullptr || T < 1 || dU < 1 || dX < 1 || !config.x0.allFinite() ||
      !(config.dt > 0.0) || !(config.init_var > 0.0) || !(config.action_cost > 0.0) ||
      config.stiffness < 0.0 || config.stiffness_vel < 0.0 || config.final_weight < 0.0 ||
      !range_ok(config.q_offset, dU, dX) || !range_ok(config.qd_offset, dU, dX)) {
    return Status::kInvalidInput;
  }
  const bool use_jacobian = config.point_jacobian.size() > 0;
  if (use_jacobian) {
    if (config.point_jacobian.rows() != 3 * P || config.point_jacobian.cols() != dU ||
        config.point_velocity_offsets.size() != config.point_offsets.size()) {
      return Status::kInvalidInput;
    }
    for (int i = 0; i < P; ++i) {
      if (!range_ok(config.point_offsets[i], 3, dX) || !range_ok(config.point_velocity_offsets[i], 3, dX)) {
        return Status::kInvalidInput;
      }
    }
  }

  // Fm = [Fx Fu]: identity on held entries, velocities replaced by increment/dt.
  Eigen::MatrixXd Fm = Eigen::MatrixXd::Zero(dX, dX + dU);
  Fm.leftCols(dX).setIdentity();
  for (int j = 0; j < dU; ++j) {
    Fm(config.q_offset + j, dX + j) = 1.0;
    Fm(config.qd_offset + j, config.qd_offset + j) = 0.0;
    Fm(config.qd_offset + j, dX + j) = 1.0 / config.dt;
  }
  if (use_jacobian) {
    for (int i = 0; i < P; ++i) {
      const int po = config.point_offsets[i];
      const int vo = config.point_velocity_offsets[i];
      Fm.block(po, dX, 3, dU) = config.point_jacobian.middleRows(3 * i, 3);
      Fm.block(vo, vo, 3, 3).setZero();
      Fm.block(vo, dX, 3, dU) = config.point_jacobian.middleRows(3 * i, 3) / config.dt;
    }
  }
  LinearGaussianDynamics dynamics;
  dynamics.Fm.assign(T, Fm);
  dynamics.fv.assign(T, Eigen::VectorXd::Zero(dX));
  dynamics.dyn_covar.assign(T, Eigen::MatrixXd::Zero(dX, dX));
  dynamics.x0mu = config.x0;
  dynamics.x0sigma = Eigen::MatrixXd::Identity(dX, dX);

  // Cost ½ (y − y0)ᵀ W (y − y0) with y0 = [x0; 0] ⇒ Cm = W, cv = −W y0, cc = ½ y0ᵀ W y0.
  QuadraticCost cost;
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(dX + dU);
  y0.head(dX) = config.x0;
  y0.segment(config.qd_offset, dU).setZero();  // regulate velocities to zero
  cost.cc = Eigen::VectorXd::Zero(T);
  for (int t = 0; t < T; ++t) {
    const double w = (t == T - 1) ? config.final_weight : 1.0;
    Eigen::VectorXd diag = Eigen::VectorXd::Zero(dX + dU);
    diag.segment(config.q_offset, dU).setConstant(w * config.stiffness);
    diag.segment(config.qd_offset, dU).setConstant(w * config.stiffness_vel);
    diag.tail(dU).setConstant(config.action_cost);
    const Eigen::MatrixXd W = diag.asDiagonal();
    cost.Cm.push_back(W);
    cost.cv.push_back(-W * y0);
    cost.cc(t) = 0.5 * y0.dot(W * y0);
  }

  LqgBackwardResult lqr;
  const Status s = lqg_backward(dynamics, cost, &lqr);
  if (s != Status::kOk) return s;
  LinearGaussianPolicy policy = std::move(lqr.policy);
  const Eigen::MatrixXd covar = config.init_var * Eigen::MatrixXd::Identity(dU, dU);
  for (int t = 0; t < T; ++t) {
    const Status cs = set_policy_covariance(t, covar, &policy);
    if (cs != Status::kOk) return cs;
  }
  *out = std::move(policy);
  return Status::kOk;
}

}  // namespace gpsplace::gps
