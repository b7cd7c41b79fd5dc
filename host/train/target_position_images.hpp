#pragma once
// Camera images labelled with where the target is, for the target-position term of the policy
// step (cnn.pose_regression; cnn::PoseTrainingSet). Table VII trains at four targets only; the
// simulator can show the fixture anywhere between them (sim::Plant::reset_to_target) with the
// arm at a pose the policy visits (sim::Plant::render_at), labelled with the fixture's position.
// No action is attached: these images teach the image path where the target is, and the policy
// step still learns actions only from the controllers' four targets.
//
// Labels: the axes on which the training targets differ (for the CNN square: base x and y), each
// mapped so that the training targets' range is [-1, 1]:
//   p_a = (x_a - c_a) / h_a,  c_a = (max_a + min_a)/2,  h_a = (max_a - min_a)/2.
// Targets are drawn uniformly over that range widened by `margin` (m) on each side.
//
// With the object's offset (cnn.pose_regression.object_offset) each label also holds, after p,
// where the held object is relative to where it should go: for its P reference points
// (x_k(q) - x*_k) / h, base frame, h the half range of the first labelled axis — the quantity
// the task cost is on, so that the image features place the object against the hole as well.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cnn/policy_trainer.hpp"
#include "sim/plant.hpp"

namespace gpsplace::host {

struct TargetPositionBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();     // c, base frame, m
  Eigen::Vector3d half_range = Eigen::Vector3d::Zero(); // h, m (0 on an axis the targets share)
  std::vector<int> axes;                                // labelled axes: those with h > 1e-6 m
  double margin = 0.0;                                  // m
  size_t outputs() const { return axes.size(); }
  // h of the first labelled axis (m): the unit of the object's offset labels and of the error
  // reports (log.csv pose_*_cm). Only for a box with outputs() > 0.
  double unit_m() const { return half_range[axes.front()]; }
};

// The box of `targets` (at least one). Throws std::invalid_argument for no targets, a
// non-finite one or a negative margin.
TargetPositionBox target_position_box(const std::vector<Eigen::Vector3d>& targets, double margin);

// p of `target` (box.outputs() values).
std::vector<float> normalised_target_position(const TargetPositionBox& box, const Eigen::Vector3d& target);

// Label components: box.outputs(), plus 3 P with the object's offset.
size_t target_position_outputs(const TargetPositionBox& box, bool object_offset, size_t object_points);

// The arm carried along with the fixture (cnn.pose_regression.arm_follows_target). An arm pose
// drawn at random stands anywhere against a fixture drawn at random: the peg is seldom over the
// hole, where the arm hides the block and the policy needs the estimate most. With `fraction`
// of the images, a pose q visited at target a is moved with the target to b: joint angles q'
// that put the object's points at x_k(q) + (b − a) (sim::solve_point_ik from q), so the object
// stands against the hole as it did in the run. Where no q' comes within 1 mm the image keeps q.
struct ArmFollowing {
  std::vector<Eigen::Vector3d> pose_targets;  // a per arm pose: the target its run had (base frame, m)
  double fraction = 0.0;                      // of the images, drawn per image; 0: off
};

// Appends `count` images to *out (its outputs set to target_position_outputs): per image a target drawn
// uniformly over the widened box (the other axes at the centre), the fixture there at
// `attitude_rad`, the arm at one of `arm_poses` drawn uniformly (rad, n each), rendered by
// `plant`, with `following` carried along with the target. `plant` is reset to each target
// (its physics state is lost). Deterministic in `seed`; the targets and poses drawn do not
// depend on `following`. Throws std::invalid_argument for no arm poses, an empty box, a set of
// other outputs, or following with a fraction outside [0, 1] or not one target per pose.
void render_target_position_images(sim::Plant& plant, const TargetPositionBox& box, double attitude_rad,
                                   const std::vector<Eigen::VectorXd>& arm_poses, size_t count, uint64_t seed,
                                   bool object_offset, cnn::PoseTrainingSet* out,
                                   const ArmFollowing& following = {});

}  // namespace gpsplace::host
