#pragma once
// Triangulation of the primitives for the software renderer. Circle directions are built from
// square roots only (multiples of 22.5°), so vertices are bit-identical on any IEEE machine.
#include <vector>

#include <Eigen/Core>

#include "sim/shape.hpp"

namespace gpsplace::sim {

struct Triangle {
  Eigen::Vector3d v[3];  // in the shape's parent frame, counter-clockwise seen from outside
  Colour colour;
};

// Number of segments of cylinders and spheres around their axis.
constexpr int kCircleSegments = 16;

// The unit circle directions (cos, sin) of k · 22.5°, k = 0..15, from sqrt only.
void circle_directions(double cos_out[kCircleSegments], double sin_out[kCircleSegments]);

// Appends the surface triangles of `shape` (placed by shape.pose) with one colour.
void append_triangles(const Shape& shape, const Colour& colour, std::vector<Triangle>* out);

}  // namespace gpsplace::sim
