#include "train/target_position_images.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "sim/image.hpp"
#include "sim/point_ik.hpp"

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
                                   bool object_offset, cnn::PoseTrainingSet* out, const ArmFollowing& following) {
  if (arm_poses.empty()) throw std::invalid_argument("target position images: no arm poses");
  if (box.axes.empty()) throw std::invalid_argument("target position images: the training targets do not differ");
  if (!(following.fraction >= 0.0 && following.fraction <= 1.0)) {
    throw std::invalid_argument("target position images: the arm-following fraction must be in [0, 1]");
  }
  const bool follow = following.fraction > 0.0;
  if (follow && following.pose_targets.size() != arm_poses.size()) {
    throw std::invalid_argument("target position images: arm following needs one target per arm pose");
  }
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
  // Its own stream, so that the targets and poses drawn are the same with following or without.
  std::mt19937_64 follow_rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> chance(0.0, 1.0);
  const sim::ChainModel& model = plant.model();
  const int tip = follow ? sim::find_link(model, model.tip_link) : -1;
  constexpr double kFollowResidualM = 1e-3;  // m: the moved pose must hold the object where asked
  sim::Image image;
  for (size_t i = 0; i < count; ++i) {
    Eigen::Vector3d target = box.centre;
    for (int a : box.axes) target[a] += (box.half_range[a] + box.margin) * unit(rng);
    const size_t index = pick(rng);
    Eigen::VectorXd q = arm_poses[index];
    if (follow && chance(follow_rng) < following.fraction) {
      const Eigen::Vector3d shift = target - following.pose_targets[index];
      std::vector<Eigen::Vector3d> goal = plant.observe_at(q, Eigen::VectorXd::Zero(q.size())).points;
      for (Eigen::Vector3d& g : goal) g += shift;
      const sim::PointIkResult moved = sim::solve_point_ik(model, tip, q, plant.object_points_in_flange(), goal);
      if (moved.mean_residual_m < kFollowResidualM) q = moved.q;
    }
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
