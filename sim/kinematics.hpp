#pragma once
// Forward kinematics and point Jacobians of a ChainModel (double precision, base frame).
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/chain_model.hpp"

namespace gpsplace::sim {

// Base <- segment frames for s = 0..n (entry 0 is the identity). q has n entries (rad).
// Throws std::invalid_argument if q has the wrong size.
std::vector<Eigen::Isometry3d> segment_poses(const ChainModel& model, const Eigen::VectorXd& q);

// Base <- link frame of model.links[link_index].
Eigen::Isometry3d link_pose(const ChainModel& model, const Eigen::VectorXd& q, int link_index);

// Same by name; throws ModelError if the link is not on the chain.
Eigen::Isometry3d link_pose(const ChainModel& model, const Eigen::VectorXd& q,
                            const std::string& link_name);

// d x / d q (3 x n) of the point x = T_base<-link(q) * point_in_link. For a revolute joint j
// with world axis w_j through o_j, column j = w_j × (x − o_j) if the link is moved by j, else 0.
Eigen::Matrix3Xd point_jacobian(const ChainModel& model, const Eigen::VectorXd& q, int link_index,
                                const Eigen::Vector3d& point_in_link);

// Angular velocity (rad/s, base frame) of segment `segment` (0..n) at joint rates qd (rad/s):
// ω = Σ_{j < segment} w_j qd_j, w_j the world axis of revolute joint j.
Eigen::Vector3d segment_angular_velocity(const ChainModel& model, const Eigen::VectorXd& q,
                                         const Eigen::VectorXd& qd, int segment);

}  // namespace gpsplace::sim
