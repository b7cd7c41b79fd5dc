#pragma once
// Deterministic software renderer: z-buffer rasterisation of triangulated primitives with flat
// shading. Only + − × ÷ and sqrt are used (no trigonometry), in double precision, compiled with
// -ffp-contract=off, so that an image is bit-identical on any IEEE-754 machine.
#include <vector>

#include <Eigen/Core>

#include "sim/image.hpp"
#include "sim/scene_config.hpp"
#include "sim/task.hpp"

namespace gpsplace::sim {

// A resolved pinhole camera. Camera frame: x right, y down, z forward (the optical axis).
struct Camera {
  int width = 200, height = 200;
  double fx = 260.0, fy = 260.0, cx = 100.0, cy = 100.0, near_clip = 0.05;
  int supersampling = 1;  // samples per pixel along each axis (CameraConfig::supersampling)
  Eigen::Matrix3d camera_from_base = Eigen::Matrix3d::Identity();  // rows: x, y, z axes
  Eigen::Vector3d position = Eigen::Vector3d::Zero();              // base frame, m
};

// Resolves a CameraConfig; when it has no position/look_at, looks at `default_look_at` from
// default_look_at + config.default_offset. Throws ConfigError if the view direction is zero or
// parallel to `up`.
Camera make_camera(const CameraConfig& config, const Eigen::Vector3d& default_look_at);

// Renders the shapes (poses in the base frame) into `out` (resized to the camera's size).
// Background: a dark grey; light: fixed direction in the base frame, ambient 0.35 + diffuse 0.65.
// With camera.supersampling = s > 1 every pixel is the rounded mean of s × s samples.
void render_scene(const Camera& camera, const std::vector<ColouredShape>& shapes, Image* out);

// Pixel coordinates (u right, v down; pixel (i, j) covers [i, i+1) × [j, j+1)) of a base-frame
// point, or false if it is behind the near plane.
bool project(const Camera& camera, const Eigen::Vector3d& base_point, double* u, double* v);

}  // namespace gpsplace::sim
