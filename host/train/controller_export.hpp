#pragma once
// Linear-Gaussian controllers (one per condition) → parameter blob bytes, with the plant's
// safety limits, state layout and condition targets: what the trainer's rollouts execute and
// what is deployed.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gps/linear_gaussian_policy.hpp"

namespace gpsplace::host {

struct DeploymentInfo {
  Eigen::VectorXd joint_lower, joint_upper;  // rad; ±inf (continuous joints) become ±1e3
  Eigen::VectorXd max_increment;             // rad per control step
  std::vector<Eigen::Vector3d> point_offsets;  // P object points in the flange frame, m
  // Per condition: P target points (base frame, m) and the target attitude about z (rad).
  std::vector<std::vector<Eigen::Vector3d>> condition_targets;
  std::vector<double> condition_attitudes;
};

// Encodes the first `steps` time steps of every policy (all the same dims) into a blob.
// The action covariances are exported as their Cholesky factors (float). Throws
// std::runtime_error when dims disagree or the encoder refuses.
std::vector<uint8_t> export_controller_blob(const std::vector<gps::LinearGaussianPolicy>& policies,
                                            int steps, const DeploymentInfo& info);

}  // namespace gpsplace::host
