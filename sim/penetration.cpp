#include "sim/penetration.hpp"

#include <algorithm>
#include <cmath>

namespace gpsplace::sim {

std::vector<Eigen::Vector3d> surface_samples(const Shape& shape) {
  std::vector<Eigen::Vector3d> local;
  switch (shape.type) {
    case ShapeType::kBox: {
      const Eigen::Vector3d h = 0.5 * shape.size;
      for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j)
          for (int k = -1; k <= 1; ++k)
            if (i != 0 || j != 0 || k != 0) local.emplace_back(i * h.x(), j * h.y(), k * h.z());
      break;
    }
    case ShapeType::kCylinder: {
      const double r = shape.size.x(), hz = 0.5 * shape.size.z();
      const double s = std::sqrt(0.5);
      const double dirs[8][2] = {{1, 0}, {s, s}, {0, 1}, {-s, s}, {-1, 0}, {-s, -s}, {0, -1}, {s, -s}};
      for (double z : {-hz, 0.0, hz})
        for (const auto& d : dirs) local.emplace_back(r * d[0], r * d[1], z);
      local.emplace_back(0, 0, -hz);
      local.emplace_back(0, 0, hz);
      break;
    }
    case ShapeType::kSphere: {
      const double r = shape.size.x(), d = r / std::sqrt(3.0);
      for (int a = 0; a < 3; ++a)
        for (double sgn : {-1.0, 1.0}) {
          Eigen::Vector3d p = Eigen::Vector3d::Zero();
          p[a] = sgn * r;
          local.push_back(p);
        }
      for (int i = 0; i < 8; ++i)
        local.emplace_back((i & 1 ? d : -d), (i & 2 ? d : -d), (i & 4 ? d : -d));
      break;
    }
  }
  for (Eigen::Vector3d& p : local) p = shape.pose * p;
  return local;
}

double point_penetration(const Shape& solid, const Eigen::Vector3d& point) {
  const Eigen::Vector3d p = solid.pose.inverse() * point;
  switch (solid.type) {
    case ShapeType::kBox: {
      const Eigen::Vector3d d = 0.5 * solid.size - p.cwiseAbs();
      return std::max(0.0, d.minCoeff());
    }
    case ShapeType::kCylinder: {
      const double radial = solid.size.x() - std::hypot(p.x(), p.y());
      const double axial = 0.5 * solid.size.z() - std::abs(p.z());
      return std::max(0.0, std::min(radial, axial));
    }
    case ShapeType::kSphere:
      return std::max(0.0, solid.size.x() - p.norm());
  }
  return 0.0;
}

}  // namespace gpsplace::sim
