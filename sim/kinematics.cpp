#include "sim/kinematics.hpp"

#include <stdexcept>

#include "sim/errors.hpp"

namespace gpsplace::sim {
namespace {

void check_size(const ChainModel& model, const Eigen::VectorXd& q) {
  if (q.size() != model.dofs()) {
    throw std::invalid_argument("kinematics: q has " + std::to_string(q.size()) +
                                " entries, the chain has " + std::to_string(model.dofs()) +
                                " joints");
  }
}

// Base <- joint frame of movable joint j before its rotation, given base <- parent segment.
Eigen::Isometry3d joint_frame(const ChainModel& model, const Eigen::Isometry3d& parent, int j) {
  return parent * model.joints[static_cast<size_t>(j)].origin;
}

}  // namespace

std::vector<Eigen::Isometry3d> segment_poses(const ChainModel& model, const Eigen::VectorXd& q) {
  check_size(model, q);
  std::vector<Eigen::Isometry3d> poses(static_cast<size_t>(model.dofs()) + 1);
  poses[0] = Eigen::Isometry3d::Identity();
  for (int j = 0; j < model.dofs(); ++j) {
    const ChainJoint& joint = model.joints[static_cast<size_t>(j)];
    poses[static_cast<size_t>(j) + 1] =
        joint_frame(model, poses[static_cast<size_t>(j)], j) *
        Eigen::AngleAxisd(q[j], joint.axis);
  }
  return poses;
}

Eigen::Isometry3d link_pose(const ChainModel& model, const Eigen::VectorXd& q, int link_index) {
  if (link_index < 0 || link_index >= static_cast<int>(model.links.size())) {
    throw std::invalid_argument("link_pose: link index out of range");
  }
  const ChainLink& link = model.links[static_cast<size_t>(link_index)];
  return segment_poses(model, q)[static_cast<size_t>(link.segment)] * link.in_segment;
}

Eigen::Isometry3d link_pose(const ChainModel& model, const Eigen::VectorXd& q,
                            const std::string& link_name) {
  const int index = find_link(model, link_name);
  if (index < 0) {
    throw ModelError(model.source + ": link '" + link_name + "': not on the chain '" +
                     model.base_link + "' -> '" + model.tip_link + "'");
  }
  return link_pose(model, q, index);
}

Eigen::Matrix3Xd point_jacobian(const ChainModel& model, const Eigen::VectorXd& q, int link_index,
                                const Eigen::Vector3d& point_in_link) {
  if (link_index < 0 || link_index >= static_cast<int>(model.links.size())) {
    throw std::invalid_argument("point_jacobian: link index out of range");
  }
  const std::vector<Eigen::Isometry3d> poses = segment_poses(model, q);
  const ChainLink& link = model.links[static_cast<size_t>(link_index)];
  const Eigen::Vector3d x = poses[static_cast<size_t>(link.segment)] * link.in_segment * point_in_link;
  Eigen::Matrix3Xd jac = Eigen::Matrix3Xd::Zero(3, model.dofs());
  for (int j = 0; j < link.segment; ++j) {
    const Eigen::Isometry3d frame = joint_frame(model, poses[static_cast<size_t>(j)], j);
    const Eigen::Vector3d w = frame.linear() * model.joints[static_cast<size_t>(j)].axis;
    jac.col(j) = w.cross(x - frame.translation());
  }
  return jac;
}

Eigen::Vector3d segment_angular_velocity(const ChainModel& model, const Eigen::VectorXd& q,
                                         const Eigen::VectorXd& qd, int segment) {
  check_size(model, q);
  check_size(model, qd);
  if (segment < 0 || segment > model.dofs()) {
    throw std::invalid_argument("segment_angular_velocity: segment index out of range");
  }
  const std::vector<Eigen::Isometry3d> poses = segment_poses(model, q);
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (int j = 0; j < segment; ++j) {
    const Eigen::Isometry3d frame = joint_frame(model, poses[static_cast<size_t>(j)], j);
    w += frame.linear() * model.joints[static_cast<size_t>(j)].axis * qd[j];
  }
  return w;
}

}  // namespace gpsplace::sim
