#pragma once
// Inverse kinematics on points held by a link: joint angles that put points fixed in the link
// at given base-frame positions (e.g. the held object's P reference points at their targets).
// Gauss–Newton on the stacked point Jacobians with a small Levenberg damping; used to script
// motions (benchmarks, tests, initial trajectories).
#include <vector>

#include <Eigen/Core>

#include "sim/chain_model.hpp"

namespace gpsplace::sim {

struct PointIkResult {
  Eigen::VectorXd q;            // rad
  double mean_residual_m = 0.0; // mean distance of the points from their targets
  int iterations = 0;
};

// Starts at q0; stops when the update is below 1e-12 rad or after max_iterations.
// points_in_link and targets must have the same size (>= 1).
PointIkResult solve_point_ik(const ChainModel& model, int link_index, const Eigen::VectorXd& q0,
                             const std::vector<Eigen::Vector3d>& points_in_link,
                             const std::vector<Eigen::Vector3d>& targets, int max_iterations = 100);

}  // namespace gpsplace::sim
