#include "cost_placement.hpp"

#include <cmath>

namespace gpsplace::gps {
namespace {

// Stacked residuals y (3·P) of the object points from their targets shifted by `shift`.
Eigen::VectorXd point_residuals(const PlacementCostConfig& config, const Eigen::VectorXd& x,
                                const Eigen::Vector3d& shift) {
  const int P = static_cast<int>(config.point_offsets.size());
  Eigen::VectorXd y(3 * P);
  for (int i = 0; i < P; ++i) {
    y.segment<3>(3 * i) = x.segment<3>(config.point_offsets[i]) - config.targets[i] - shift;
  }
  return y;
}

// Adds w [α1 s + α2 log(ρ + s)] of residuals y (s = ‖y‖²) and its derivatives (header) to
// step t of `out`.
void add_point_term(const PlacementCostConfig& config, const Eigen::VectorXd& y, double w, int t,
                    CostDerivatives* out) {
  const int P = static_cast<int>(config.point_offsets.size());
  const double s = y.squaredNorm();
  const double q = config.rho + s;
  out->l(t) += w * (config.alpha1 * s + config.alpha2 * std::log(q));
  const Eigen::VectorXd gy = w * (2.0 * config.alpha1 + 2.0 * config.alpha2 / q) * y;
  Eigen::MatrixXd hy = (-4.0 * w * config.alpha2 / (q * q)) * (y * y.transpose());
  hy.diagonal().array() += w * (2.0 * config.alpha1 + 2.0 * config.alpha2 / q);
  // Scatter onto the state entries; offsets may repeat or overlap, so accumulate.
  for (int i = 0; i < P; ++i) {
    const int oi = config.point_offsets[i];
    out->lx.block(t, oi, 1, 3) += gy.segment<3>(3 * i).transpose();
    for (int j = 0; j < P; ++j) {
      const int oj = config.point_offsets[j];
      out->lxx[t].block<3, 3>(oi, oj) += hy.block<3, 3>(3 * i, 3 * j);
    }
  }
}

}  // namespace

Status validate_placement_cost(const PlacementCostConfig& config, int dX) {
  if (config.point_offsets.empty() || config.point_offsets.size() != config.targets.size() ||
      !(config.rho > 0.0) || config.time_weights.size() < 1 || !config.time_weights.allFinite()) {
    return Status::kInvalidInput;
  }
  if (config.approach_weights.size() != 0 &&
      (config.approach_weights.size() != config.time_weights.size() || !config.approach_weights.allFinite() ||
       !config.approach_offset.allFinite())) {
    return Status::kInvalidInput;
  }
  for (int o : config.point_offsets) {
    if (o < 0 || o + 3 > dX) return Status::kInvalidInput;
  }
  for (const Eigen::Vector3d& p : config.targets) {
    if (!p.allFinite()) return Status::kInvalidInput;
  }
  return Status::kOk;
}

double placement_task_cost(const PlacementCostConfig& config, const Eigen::VectorXd& x) {
  const double s = point_residuals(config, x, Eigen::Vector3d::Zero()).squaredNorm();
  return config.alpha1 * s + config.alpha2 * std::log(config.rho + s);
}

Status placement_cost_derivatives(const PlacementCostConfig& config, const Eigen::MatrixXd& X,
                                  const Eigen::MatrixXd& U, CostDerivatives* out) {
  const int T = static_cast<int>(config.time_weights.size());
  const int dX = static_cast<int>(X.cols());
  const int dU = static_cast<int>(U.cols());
  if (out == nullptr || validate_placement_cost(config, dX) != Status::kOk || X.rows() != T ||
      U.rows() != T || dU < 1 || !X.allFinite() || !U.allFinite()) {
    return Status::kInvalidInput;
  }
  const bool approach = config.approach_weights.size() != 0;
  out->l = Eigen::VectorXd::Zero(T);
  out->lx = Eigen::MatrixXd::Zero(T, dX);
  out->lu.resize(T, dU);
  out->lxx.assign(T, Eigen::MatrixXd::Zero(dX, dX));
  out->luu.assign(T, config.action_weight * Eigen::MatrixXd::Identity(dU, dU));
  out->lux.assign(T, Eigen::MatrixXd::Zero(dU, dX));
  for (int t = 0; t < T; ++t) {
    const Eigen::VectorXd x = X.row(t).transpose();
    add_point_term(config, point_residuals(config, x, Eigen::Vector3d::Zero()), config.time_weights(t), t, out);
    if (approach && config.approach_weights(t) != 0.0) {
      add_point_term(config, point_residuals(config, x, config.approach_offset), config.approach_weights(t), t, out);
    }
    const Eigen::VectorXd u = U.row(t).transpose();
    out->l(t) += 0.5 * config.action_weight * u.squaredNorm();
    out->lu.row(t) = config.action_weight * u.transpose();
  }
  return Status::kOk;
}

}  // namespace gpsplace::gps
