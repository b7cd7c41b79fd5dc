#pragma once
// Geometric penetration of one rigid body into static solids, measured by sampling the body's
// surface: an independent check of the contact solver (ODE's contact depths are the other).
#include <vector>

#include <Eigen/Core>

#include "sim/shape.hpp"

namespace gpsplace::sim {

// Points on the surface of a shape, in the shape's parent frame: box corners, edge midpoints
// and face centres (26); cylinder rims at both ends and the middle (8 each) plus cap centres;
// sphere poles and diagonals (14).
std::vector<Eigen::Vector3d> surface_samples(const Shape& shape);

// How deep (m) a point given in the shape's parent frame lies inside the solid shape: the
// distance to the nearest face, 0 when outside.
double point_penetration(const Shape& solid, const Eigen::Vector3d& point);

}  // namespace gpsplace::sim
