#pragma once
// Helpers shared by the simulation tests: inverse kinematics on the object's reference points
// (Gauss–Newton with the point Jacobians) to build command sequences.
#include <vector>

#include <Eigen/Core>

#include "sim/kinematics.hpp"
#include "sim/plant.hpp"

namespace gpsplace::sim::testing {

// Joint angles near q0 that put the plant's P object points (flange frame) at `targets`
// (base frame). Returns the residual mean distance (m) in *residual.
inline Eigen::VectorXd solve_ik(const Plant& plant, const Eigen::VectorXd& q0,
                                const std::vector<Eigen::Vector3d>& targets, double* residual) {
  const ChainModel& model = plant.model();
  const int tip = find_link(model, model.tip_link);
  const std::vector<Eigen::Vector3d>& pts = plant.object_points_in_flange();
  const int p = static_cast<int>(pts.size());
  Eigen::VectorXd q = q0;
  for (int iter = 0; iter < 100; ++iter) {
    Eigen::VectorXd err(3 * p);
    Eigen::MatrixXd jac(3 * p, model.dofs());
    const Eigen::Isometry3d flange = link_pose(model, q, tip);
    for (int i = 0; i < p; ++i) {
      err.segment<3>(3 * i) = targets[static_cast<size_t>(i)] - flange * pts[static_cast<size_t>(i)];
      jac.block(3 * i, 0, 3, model.dofs()) = point_jacobian(model, q, tip, pts[static_cast<size_t>(i)]);
    }
    if (err.norm() < 1e-12) break;
    const Eigen::MatrixXd jtj = jac.transpose() * jac + 1e-9 * Eigen::MatrixXd::Identity(model.dofs(), model.dofs());
    q += jtj.ldlt().solve(jac.transpose() * err);
  }
  double sum = 0.0;
  const Eigen::Isometry3d flange = link_pose(model, q, tip);
  for (int i = 0; i < p; ++i) sum += (targets[static_cast<size_t>(i)] - flange * pts[static_cast<size_t>(i)]).norm();
  if (residual) *residual = sum / p;
  return q;
}

// Target points of the plant's current condition shifted by `offset` (base frame).
inline std::vector<Eigen::Vector3d> shifted_targets(const Plant& plant, const Eigen::Vector3d& offset) {
  std::vector<Eigen::Vector3d> t = plant.target_points();
  for (Eigen::Vector3d& p : t) p += offset;
  return t;
}

// Commands a straight-line motion of the object points from `from` to `to` offsets (relative to
// the targets) in `steps` control steps, solving IK per step; returns the last command.
inline Eigen::VectorXd move_linear(Plant& plant, Eigen::VectorXd q, const Eigen::Vector3d& from,
                                   const Eigen::Vector3d& to, int steps) {
  for (int k = 1; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    double residual = 0.0;
    q = solve_ik(plant, q, shifted_targets(plant, from + s * (to - from)), &residual);
    plant.step(q);
  }
  return q;
}

}  // namespace gpsplace::sim::testing
