#include "train/target_position_images.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "sim/image.hpp"

namespace gpsplace::host {

TargetPositionBox target_position_box(const std::vector<Eigen::Vector3d>& targets, double margin) {
  if (targets.empty()) throw std::invalid_argument("target position box: no targets");
  if (!(margin >= 0.0) || !std::isfinite(margin)) {
    throw std::invalid_argument("target position box: the margin must be finite and >= 0");
  }
  Eigen::Vector3d lo = targets[0], hi = targets[0];
  for (const Eigen::Vector3d& t : targets) {
    if (!t.allFinite()) throw std::invalid_argument("target position box: a non-finite target");
    lo = lo.cwiseMin(t);
    hi = hi.cwiseMax(t);
  }
  TargetPositionBox box;
  box.centre = 0.5 * (lo + hi);
  box.half_range = 0.5 * (hi - lo);
  box.margin = margin;
  for (int a = 0; a < 3; ++a) {
    if (box.half_range[a] > 1e-6) box.axes.push_back(a);
  }
  return box;
}

std::vector<float> normalised_target_position(const TargetPositionBox& box, const Eigen::Vector3d& target) {
  std::vector<float> p;
  for (int a : box.axes) p.push_back(static_cast<float>((target[a] - box.centre[a]) / box.half_range[a]));
  return p;
}

size_t target_position_outputs(const TargetPositionBox& box, bool object_offset, size_t object_points) {
  return box.outputs() + (object_offset ? 3 * object_points : 0);
}

void render_target_position_images(sim::Plant& plant, const TargetPositionBox& box, double attitude_rad,
                                   const std::vector<Eigen::VectorXd>& arm_poses, size_t count, uint64_t seed,
                                   bool object_offset, cnn::PoseTrainingSet* out) {
  if (arm_poses.empty()) throw std::invalid_argument("target position images: no arm poses");
  if (box.axes.empty()) throw std::invalid_argument("target position images: the training targets do not differ");
  const size_t points = plant.object_points_in_flange().size();
  const size_t outputs = target_position_outputs(box, object_offset, points);
  if (out->count > 0 && out->outputs != outputs) {
    throw std::invalid_argument("target position images: the set has other label components");
  }
  out->outputs = outputs;
  const double unit_m = box.unit_m();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<size_t> pick(0, arm_poses.size() - 1);
  sim::Image image;
  for (size_t i = 0; i < count; ++i) {
    Eigen::Vector3d target = box.centre;
    for (int a : box.axes) target[a] += (box.half_range[a] + box.margin) * unit(rng);
    const Eigen::VectorXd& q = arm_poses[pick(rng)];
    plant.reset_to_target(target, attitude_rad, seed + i);
    plant.render_at(q, image);
    out->images.insert(out->images.end(), image.rgb.begin(), image.rgb.end());
    const std::vector<float> p = normalised_target_position(box, target);
    out->position.insert(out->position.end(), p.begin(), p.end());
    if (object_offset) {
      const std::vector<Eigen::Vector3d> at = plant.observe_at(q, Eigen::VectorXd::Zero(q.size())).points;
      const std::vector<Eigen::Vector3d> goal = plant.target_points();
      for (size_t k = 0; k < points; ++k)
        for (int a = 0; a < 3; ++a) out->position.push_back(static_cast<float>((at[k][a] - goal[k][a]) / unit_m));
    }
    ++out->count;
  }
}

}  // namespace gpsplace::host
