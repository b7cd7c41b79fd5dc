#include "sim/triangle_mesh.hpp"

#include <cmath>

namespace gpsplace::sim {
namespace {

// Orients a triangle so that its normal points away from `centre` (all primitives are convex).
void push_outward(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const Eigen::Vector3d& centre, const Colour& colour, std::vector<Triangle>* out) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  Triangle t;
  t.colour = colour;
  t.v[0] = a;
  if (n.dot(a + b + c - 3.0 * centre) >= 0.0) {
    t.v[1] = b; t.v[2] = c;
  } else {
    t.v[1] = c; t.v[2] = b;
  }
  out->push_back(t);
}

void push_quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
               const Eigen::Vector3d& d, const Eigen::Vector3d& centre, const Colour& colour,
               std::vector<Triangle>* out) {
  push_outward(a, b, c, centre, colour, out);
  push_outward(a, c, d, centre, colour, out);
}

}  // namespace

void circle_directions(double cos_out[kCircleSegments], double sin_out[kCircleSegments]) {
  // First quadrant: cos 0°, 22.5°, 45°, 67.5° from half-angle formulas.
  const double s2 = std::sqrt(2.0);
  const double q[4] = {1.0, 0.5 * std::sqrt(2.0 + s2), 0.5 * s2, 0.5 * std::sqrt(2.0 - s2)};
  for (int k = 0; k < kCircleSegments; ++k) {
    const int quadrant = k / 4, i = k % 4;
    const double c = q[i], s = q[(4 - i) % 4] * (i == 0 ? 0.0 : 1.0);  // sin(i·22.5°) = cos((4−i)·22.5°)
    switch (quadrant) {
      case 0: cos_out[k] = c; sin_out[k] = s; break;
      case 1: cos_out[k] = -s; sin_out[k] = c; break;
      case 2: cos_out[k] = -c; sin_out[k] = -s; break;
      default: cos_out[k] = s; sin_out[k] = -c; break;
    }
  }
}

void append_triangles(const Shape& shape, const Colour& colour, std::vector<Triangle>* out) {
  const Eigen::Isometry3d& T = shape.pose;
  const Eigen::Vector3d centre = T.translation();
  switch (shape.type) {
    case ShapeType::kBox: {
      const Eigen::Vector3d h = 0.5 * shape.size;
      Eigen::Vector3d p[8];
      for (int i = 0; i < 8; ++i) {
        p[i] = T * Eigen::Vector3d(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
      }
      const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                               {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
      for (const auto& f : faces) push_quad(p[f[0]], p[f[1]], p[f[2]], p[f[3]], centre, colour, out);
      break;
    }
    case ShapeType::kCylinder: {
      double c[kCircleSegments], s[kCircleSegments];
      circle_directions(c, s);
      const double r = shape.size.x(), hz = 0.5 * shape.size.z();
      const Eigen::Vector3d top = T * Eigen::Vector3d(0, 0, hz), bottom = T * Eigen::Vector3d(0, 0, -hz);
      for (int k = 0; k < kCircleSegments; ++k) {
        const int k2 = (k + 1) % kCircleSegments;
        const Eigen::Vector3d a0 = T * Eigen::Vector3d(r * c[k], r * s[k], -hz);
        const Eigen::Vector3d b0 = T * Eigen::Vector3d(r * c[k2], r * s[k2], -hz);
        const Eigen::Vector3d a1 = T * Eigen::Vector3d(r * c[k], r * s[k], hz);
        const Eigen::Vector3d b1 = T * Eigen::Vector3d(r * c[k2], r * s[k2], hz);
        push_quad(a0, b0, b1, a1, centre, colour, out);
        push_outward(top, a1, b1, centre, colour, out);
        push_outward(bottom, a0, b0, centre, colour, out);
      }
      break;
    }
    case ShapeType::kSphere: {
      double c[kCircleSegments], s[kCircleSegments];
      circle_directions(c, s);
      const double r = shape.size.x();
      // Latitudes −90°..90° in 22.5° steps: (cos, sin) = (c[k], s[k]) for k = 12..15, 0..4.
      const int lat[9] = {12, 13, 14, 15, 0, 1, 2, 3, 4};
      auto vertex = [&](int li, int k) {
        const double cl = c[lat[li]], sl = s[lat[li]];
        return Eigen::Vector3d(T * Eigen::Vector3d(r * cl * c[k], r * cl * s[k], r * sl));
      };
      for (int li = 0; li < 8; ++li) {
        for (int k = 0; k < kCircleSegments; ++k) {
          const int k2 = (k + 1) % kCircleSegments;
          const Eigen::Vector3d a = vertex(li, k), b = vertex(li, k2), d = vertex(li + 1, k),
                                e = vertex(li + 1, k2);
          if (li > 0) push_outward(a, b, e, centre, colour, out);
          if (li < 7) push_outward(a, e, d, centre, colour, out);
        }
      }
      break;
    }
  }
}

}  // namespace gpsplace::sim
