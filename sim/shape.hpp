#pragma once
// A collision/visual primitive placed in some parent frame (a link, the flange, the base).
#include <Eigen/Geometry>

namespace gpsplace::sim {

enum class ShapeType { kBox, kCylinder, kSphere };

struct Shape {
  ShapeType type = ShapeType::kBox;
  // Box: full edge lengths (m). Cylinder: size.x() = radius, size.z() = length along local z.
  // Sphere: size.x() = radius.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // parent <- shape
};

inline Shape make_box(const Eigen::Vector3d& edges, const Eigen::Isometry3d& pose) {
  Shape s; s.type = ShapeType::kBox; s.size = edges; s.pose = pose; return s;
}
inline Shape make_cylinder(double radius, double length, const Eigen::Isometry3d& pose) {
  Shape s; s.type = ShapeType::kCylinder; s.size = Eigen::Vector3d(radius, 0.0, length);
  s.pose = pose; return s;
}
inline Shape make_sphere(double radius, const Eigen::Isometry3d& pose) {
  Shape s; s.type = ShapeType::kSphere; s.size = Eigen::Vector3d(radius, 0.0, 0.0);
  s.pose = pose; return s;
}

// RGB colour in [0, 1] used by the renderer.
struct Colour {
  double r = 0.7, g = 0.7, b = 0.7;
};

}  // namespace gpsplace::sim
