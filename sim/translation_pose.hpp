#pragma once
// A pure translation as a rigid transform: the fixtures' parts are placed with it.
#include <Eigen/Geometry>

namespace gpsplace::sim {

// The transform that moves a point by (x, y, z) m without rotating it.
inline Eigen::Isometry3d translation_pose(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

}  // namespace gpsplace::sim
