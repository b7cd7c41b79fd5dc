#pragma once
// Helpers shared by the simulation tests: inverse kinematics on the object's reference points
// (Gauss–Newton with the point Jacobians) to build command sequences.
#include <vector>

#include <Eigen/Core>

#include "sim/kinematics.hpp"
#include "sim/plant.hpp"
#include "sim/point_ik.hpp"

namespace gpsplace::sim::testing {

// Joint angles near q0 that put the plant's P object points (flange frame) at `targets`
// (base frame). Returns the residual mean distance (m) in *residual.
inline Eigen::VectorXd solve_ik(const Plant& plant, const Eigen::VectorXd& q0,
                                const std::vector<Eigen::Vector3d>& targets, double* residual) {
  const ChainModel& model = plant.model();
  const PointIkResult r = solve_point_ik(model, find_link(model, model.tip_link), q0,
                                         plant.object_points_in_flange(), targets);
  if (residual) *residual = r.mean_residual_m;
  return r.q;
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
