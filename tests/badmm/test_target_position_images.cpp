// Images labelled with the target's position for cnn.pose_regression (target_position_images.hpp):
// the box and its normalisation, labels that say where the rendered fixture is, determinism, and
// bad input refused.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sim/image.hpp"
#include "plant_test_camera.hpp"
#include "sim/plant.hpp"
#include "train/target_position_images.hpp"

namespace gpsplace::host {
namespace {

// The 4 vertices of a 20 cm square around `centre` at its height.
std::vector<Eigen::Vector3d> square_around(const Eigen::Vector3d& centre) {
  std::vector<Eigen::Vector3d> v;
  for (double dx : {-0.1, 0.1})
    for (double dy : {-0.1, 0.1}) v.push_back(centre + Eigen::Vector3d(dx, dy, 0.0));
  return v;
}

TEST(TargetPositionBox, LabelsTheAxesTheTargetsSpanWithTheVerticesAtPlusMinusOne) {
  const Eigen::Vector3d c(-0.70, -0.16, 0.17);
  const TargetPositionBox box = target_position_box(square_around(c), 0.02);
  ASSERT_EQ(box.axes, (std::vector<int>{0, 1}));  // z is shared: not a label
  EXPECT_LT((box.centre - c).norm(), 1e-12);
  EXPECT_NEAR(box.half_range[0], 0.1, 1e-12);
  EXPECT_NEAR(box.half_range[1], 0.1, 1e-12);
  EXPECT_EQ(box.half_range[2], 0.0);
  const std::vector<float> p = normalised_target_position(box, c + Eigen::Vector3d(0.1, -0.1, 0.0));
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p[0], 1.0f, 1e-6);
  EXPECT_NEAR(p[1], -1.0f, 1e-6);
  const std::vector<float> mid = normalised_target_position(box, c + Eigen::Vector3d(0.05, 0.0, 0.3));
  EXPECT_NEAR(mid[0], 0.5f, 1e-6);
  EXPECT_NEAR(mid[1], 0.0f, 1e-6);

  EXPECT_THROW(target_position_box({}, 0.0), std::invalid_argument);
  EXPECT_THROW(target_position_box(square_around(c), -0.01), std::invalid_argument);
  EXPECT_THROW(target_position_box({Eigen::Vector3d(NAN, 0, 0)}, 0.0), std::invalid_argument);
}

TEST(TargetPositionImages, EachLabelIsWhereTheRenderedFixtureIs) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  plant.reset(0, 1);
  const Eigen::Vector3d c = plant.condition(0).target;
  const double margin = 0.03;
  const TargetPositionBox box = target_position_box(square_around(c), margin);
  Eigen::VectorXd bent = plant.start_pose();
  bent[1] += 0.1;
  const std::vector<Eigen::VectorXd> poses{plant.start_pose(), bent};
  cnn::PoseTrainingSet set;
  render_target_position_images(plant, box, 0.0, poses, 8, 42, false, &set);
  ASSERT_EQ(set.count, 8u);
  ASSERT_EQ(set.outputs, 2u);
  const size_t image_bytes = 32 * 32 * 3;
  ASSERT_EQ(set.images.size(), 8 * image_bytes);
  ASSERT_EQ(set.position.size(), 16u);
  const float bound = static_cast<float>(1.0 + margin / 0.1);
  double spread = 0.0;
  for (size_t i = 0; i < set.count; ++i) {
    for (size_t a = 0; a < 2; ++a) {
      EXPECT_LE(std::fabs(set.position[i * 2 + a]), bound);
      spread += std::fabs(set.position[i * 2 + a]);
    }
    // Re-render from the label: one of the two arm poses gives exactly the stored image.
    const Eigen::Vector3d target =
        c + Eigen::Vector3d(0.1 * set.position[i * 2], 0.1 * set.position[i * 2 + 1], 0.0);
    plant.reset_to_target(target, 0.0, 3);
    size_t best = image_bytes;
    for (const Eigen::VectorXd& q : poses) {
      sim::Image image;
      plant.render_at(q, image);
      size_t differing = 0;
      for (size_t b = 0; b < image_bytes; ++b) differing += image.rgb[b] != set.images[i * image_bytes + b];
      best = std::min(best, differing);
    }
    // The label is a float: the re-rendered fixture may sit a few micrometres off.
    EXPECT_LT(best, image_bytes / 200) << "image " << i;
  }
  EXPECT_GT(spread / 16.0, 0.25);  // the targets do spread over the box
  // Images of different targets differ.
  size_t differing = 0;
  for (size_t b = 0; b < image_bytes; ++b) differing += set.images[b] != set.images[image_bytes + b];
  EXPECT_GT(differing, 0u);

  cnn::PoseTrainingSet again;
  render_target_position_images(plant, box, 0.0, poses, 8, 42, false, &again);
  EXPECT_EQ(again.images, set.images);
  EXPECT_EQ(again.position, set.position);
  render_target_position_images(plant, box, 0.0, poses, 2, 43, false, &again);  // appends
  EXPECT_EQ(again.count, 10u);
  EXPECT_EQ(again.position.size(), 20u);
}

TEST(TargetPositionImages, BadInputIsRefused) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  const Eigen::Vector3d c = plant.condition(0).target;
  const TargetPositionBox box = target_position_box(square_around(c), 0.0);
  cnn::PoseTrainingSet set;
  EXPECT_THROW(render_target_position_images(plant, box, 0.0, {}, 1, 1, false, &set), std::invalid_argument);
  const TargetPositionBox point = target_position_box({c}, 0.0);  // nothing to label
  EXPECT_THROW(render_target_position_images(plant, point, 0.0, {plant.start_pose()}, 1, 1, false, &set),
               std::invalid_argument);
  set.count = 1;
  set.outputs = 3;
  EXPECT_THROW(render_target_position_images(plant, box, 0.0, {plant.start_pose()}, 1, 1, false, &set),
               std::invalid_argument);
  // A set of target-only labels does not take labels with the object's offset.
  cnn::PoseTrainingSet plain;
  render_target_position_images(plant, box, 0.0, {plant.start_pose()}, 1, 1, false, &plain);
  EXPECT_THROW(render_target_position_images(plant, box, 0.0, {plant.start_pose()}, 1, 1, true, &plain),
               std::invalid_argument);
}

// cnn.pose_regression.object_offset: after the target's p, the object's P points relative to
// their targets in units of the box's half range — what forward kinematics at the image's arm
// pose gives, the same images as without it.
TEST(TargetPositionImages, TheObjectOffsetIsWhereTheArmHoldsTheObjectAgainstTheTarget) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  plant.reset(0, 1);
  const Eigen::Vector3d c = plant.condition(0).target;
  const TargetPositionBox box = target_position_box(square_around(c), 0.0);
  const size_t P = plant.object_points_in_flange().size();
  EXPECT_EQ(target_position_outputs(box, false, P), 2u);
  EXPECT_EQ(target_position_outputs(box, true, P), 2u + 3 * P);
  Eigen::VectorXd bent = plant.start_pose();
  bent[2] -= 0.2;
  cnn::PoseTrainingSet with, without;
  render_target_position_images(plant, box, 0.0, {bent}, 4, 9, true, &with);
  render_target_position_images(plant, box, 0.0, {bent}, 4, 9, false, &without);
  ASSERT_EQ(with.outputs, 2 + 3 * P);
  EXPECT_EQ(with.images, without.images);
  const size_t L = with.outputs;
  for (size_t i = 0; i < with.count; ++i) {
    EXPECT_EQ(with.position[i * L], without.position[i * 2]);
    EXPECT_EQ(with.position[i * L + 1], without.position[i * 2 + 1]);
    const Eigen::Vector3d target = c + Eigen::Vector3d(0.1 * without.position[i * 2], 0.1 * without.position[i * 2 + 1], 0.0);
    plant.reset_to_target(target, 0.0, 3);
    const std::vector<Eigen::Vector3d> at = plant.observe_at(bent, Eigen::VectorXd::Zero(bent.size())).points;
    const std::vector<Eigen::Vector3d> goal = plant.target_points();
    double offset_m = 0.0;
    for (size_t k = 0; k < P; ++k) {
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(with.position[i * L + 2 + 3 * k + a], (at[k][a] - goal[k][a]) / 0.1, 1e-4) << i << " " << k;
      }
      offset_m += (at[k] - goal[k]).norm();
    }
    EXPECT_GT(offset_m / P, 0.05);  // the bent arm holds the object well away from the hole
  }
}

// cnn.pose_regression.arm_follows_target: a pose visited at one target, carried to the drawn
// one, holds the object against the new target as it held it against its own — the object
// offset labels say so — while without following the offset changes with the target. The
// targets' labels and the draws of the targets are those without following.
TEST(TargetPositionImages, AFollowingArmHoldsTheObjectAgainstTheDrawnTargetAsInItsRun) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  plant.reset(0, 1);
  const Eigen::Vector3d c = plant.condition(0).target;
  const TargetPositionBox box = target_position_box(square_around(c), 0.0);
  const size_t P = plant.object_points_in_flange().size();
  Eigen::VectorXd over = plant.start_pose();
  over[1] += 0.05;
  // Where `over` holds the object against the fixture at c (m, base frame).
  const std::vector<Eigen::Vector3d> at_c = plant.observe_at(over, Eigen::VectorXd::Zero(over.size())).points;
  const std::vector<Eigen::Vector3d> goal_c = plant.target_points();
  cnn::PoseTrainingSet followed, still;
  ArmFollowing following{{c}, 1.0};
  render_target_position_images(plant, box, 0.0, {over}, 6, 5, true, &followed, following);
  render_target_position_images(plant, box, 0.0, {over}, 6, 5, true, &still);
  ASSERT_EQ(followed.count, 6u);
  const size_t L = followed.outputs;
  ASSERT_EQ(L, 2 + 3 * P);
  double still_change_m = 0.0;
  for (size_t i = 0; i < followed.count; ++i) {
    EXPECT_EQ(followed.position[i * L], still.position[i * L]);
    EXPECT_EQ(followed.position[i * L + 1], still.position[i * L + 1]);
    for (size_t k = 0; k < P; ++k) {
      for (int a = 0; a < 3; ++a) {
        const double in_run = (at_c[k][a] - goal_c[k][a]) / 0.1;
        EXPECT_NEAR(followed.position[i * L + 2 + 3 * k + a], in_run, 1e-2) << i << " " << k;  // 1 mm
        still_change_m += 0.1 * std::abs(still.position[i * L + 2 + 3 * k + a] - in_run);
      }
    }
  }
  EXPECT_GT(still_change_m / static_cast<double>(followed.count * P), 0.02);  // targets 0-14 cm from c
  EXPECT_NE(followed.images, still.images);
  // With a fraction of 0.5 each image is one or the other, about half of each.
  cnn::PoseTrainingSet half, all, none_follow;
  const size_t n = 40;
  render_target_position_images(plant, box, 0.0, {over}, n, 6, true, &half, ArmFollowing{{c}, 0.5});
  render_target_position_images(plant, box, 0.0, {over}, n, 6, true, &all, ArmFollowing{{c}, 1.0});
  render_target_position_images(plant, box, 0.0, {over}, n, 6, true, &none_follow);
  const size_t bytes = half.images.size() / n;
  int followed_images = 0;
  for (size_t i = 0; i < n; ++i) {
    auto image = [&](const cnn::PoseTrainingSet& set) {
      return std::vector<uint8_t>(set.images.begin() + static_cast<std::ptrdiff_t>(i * bytes),
                                  set.images.begin() + static_cast<std::ptrdiff_t>((i + 1) * bytes));
    };
    const bool is_followed = image(half) == image(all);
    EXPECT_TRUE(is_followed || image(half) == image(none_follow)) << i;
    followed_images += is_followed ? 1 : 0;
  }
  EXPECT_GE(followed_images, 10);
  EXPECT_LE(followed_images, 30);
  // Refused: no target per pose, a fraction outside [0, 1].
  cnn::PoseTrainingSet none;
  EXPECT_THROW(render_target_position_images(plant, box, 0.0, {over}, 1, 5, true, &none, ArmFollowing{{}, 0.5}),
               std::invalid_argument);
  EXPECT_THROW(render_target_position_images(plant, box, 0.0, {over}, 1, 5, true, &none, ArmFollowing{{c}, 1.5}),
               std::invalid_argument);
  EXPECT_EQ(none.count, 0u);
}

}  // namespace
}  // namespace gpsplace::host
