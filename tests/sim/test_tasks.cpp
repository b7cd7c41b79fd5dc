// Book and hanger tasks: a correct placement succeeds, the constraint holds geometrically (the
// fixture stops a misplaced object), the corridor tests reject poses inside the fixture.
#include <cmath>

#include <gtest/gtest.h>

#include "sim/penetration.hpp"
#include "sim/plant.hpp"
#include "sim_test_util.hpp"

namespace gpsplace::sim {
namespace {

using testing::move_linear;
using testing::solve_ik;

// Offsets are in the target frame F; converted to base-frame offsets for the IK helpers.
Eigen::Vector3d in_base(const Plant& plant, const Eigen::Vector3d& offset_in_target) {
  return plant.target_frame().linear() * offset_in_target;
}

Eigen::VectorXd approach(Plant& plant, const Eigen::Vector3d& above_in_target, int steps) {
  const Eigen::Vector3d start = plant.observe().points[0] - plant.target_points()[0];
  return move_linear(plant, plant.start_pose(), start, in_base(plant, above_in_target), steps);
}

TEST(BookTask, PlacesTheBookInTheRotatedSlot) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kBook));
  ASSERT_EQ(plant.num_conditions(), 3);
  for (int c = 0; c < 3; ++c) {
    plant.reset(c, 1);
    // The start attitude is 0; the target is 30°, 60°, 90°.
    const Metrics before = plant.metrics();
    ASSERT_TRUE(before.attitude_error_rad.has_value());
    EXPECT_NEAR(*before.attitude_error_rad, -plant.condition(c).attitude_rad, 1e-9);
    Eigen::VectorXd q = approach(plant, Eigen::Vector3d(0, 0, 0.15), 8);
    q = move_linear(plant, q, in_base(plant, {0, 0, 0.15}), in_base(plant, {0, 0, -0.003}), 10);
    plant.step(q);
    const Metrics m = plant.metrics();
    EXPECT_TRUE(m.constraint_ok) << "condition " << c;
    EXPECT_TRUE(m.success) << "condition " << c << " error " << m.placement_error_m;
    EXPECT_LT(std::abs(*m.attitude_error_rad), 0.02);
  }
}

TEST(BookTask, PartitionIsNeverPenetratedByABookOffTheSlot) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kBook));
  plant.reset(0, 1);
  const BookGeometry g = make_default_task_config(TaskKind::kBook).book;
  const double half_slot = 0.5 * g.thickness + g.clearance;
  const double across = half_slot + 0.5 * g.partition_thickness;  // centred over a partition
  const double tolerance = plant.task().penetration_tolerance();
  Eigen::VectorXd q = approach(plant, Eigen::Vector3d(across, 0, 0.15), 8);
  // Push down onto the partition, to the shelf board's level.
  for (int k = 1; k <= 12; ++k) {
    const double z = 0.15 * (1.0 - std::min(1.0, k / 10.0));
    q = solve_ik(plant, q, testing::shifted_targets(plant, in_base(plant, {across, 0, z})), nullptr);
    plant.step(q);
    // Geometric check: below the partition's top, the book's thickness interval across the
    // slot must not overlap the partition's.
    const Eigen::Vector3d bottom = plant.target_frame().inverse() * plant.observe().points[0];
    if (bottom.z() < g.partition_height - tolerance) {
      const double lo = bottom.x() - 0.5 * g.thickness, hi = bottom.x() + 0.5 * g.thickness;
      const double overlap = std::min(hi, half_slot + g.partition_thickness) - std::max(lo, half_slot);
      EXPECT_LT(overlap, tolerance) << "step " << k << " bottom " << bottom.transpose();
    }
  }
  const Metrics m = plant.metrics();
  EXPECT_LT(m.max_contact_depth_m, tolerance);
  EXPECT_LT(m.max_geometric_penetration_m, tolerance);
  EXPECT_FALSE(m.success);
}

TEST(BookTask, CorridorRejectsABookInsideAPartition) {
  const TaskConfig tc = make_default_task_config(TaskKind::kBook);
  const std::unique_ptr<Task> task = make_task(tc);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  EXPECT_TRUE(task->corridor_ok(pose, 1e-3));
  pose.translation() = Eigen::Vector3d(0.5 * tc.book.thickness + tc.book.clearance, 0.0, 0.0) +
                       Eigen::Vector3d(0.005, 0, 0.02);
  EXPECT_FALSE(task->corridor_ok(pose, 1e-3));
  pose.translation().z() = tc.book.partition_height + 0.01;  // above the partitions: free
  EXPECT_TRUE(task->corridor_ok(pose, 1e-3));
}

TEST(HangerTask, HookComesDownOverTheRail) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kHanger));
  for (int c = 0; c < plant.num_conditions(); ++c) {
    plant.reset(c, 2);
    Eigen::VectorXd q = approach(plant, Eigen::Vector3d(0, 0, 0.06), 8);
    q = move_linear(plant, q, in_base(plant, {0, 0, 0.06}), in_base(plant, {0, 0, -0.003}), 8);
    plant.step(q);
    const Metrics m = plant.metrics();
    EXPECT_TRUE(m.constraint_ok) << "condition " << c;
    EXPECT_TRUE(m.success) << "condition " << c << " error " << m.placement_error_m;
    EXPECT_FALSE(m.attitude_error_rad.has_value());
  }
}

TEST(HangerTask, HookCannotGoBelowTheRail) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kHanger));
  plant.reset(0, 2);
  const double tolerance = plant.task().penetration_tolerance();
  Eigen::VectorXd q = approach(plant, Eigen::Vector3d(0, 0, 0.06), 8);
  // Command the hook 3 cm below the rail's top: the rail must hold it at the top (height).
  q = move_linear(plant, q, in_base(plant, {0, 0, 0.06}), in_base(plant, {0, 0, -0.03}), 8);
  plant.step(q);
  const Eigen::Vector3d hook = plant.target_frame().inverse() * plant.observe().points[0];
  EXPECT_GT(hook.z(), -tolerance);
  EXPECT_LT(hook.z(), 0.002);
  const Metrics m = plant.metrics();
  EXPECT_LT(m.max_contact_depth_m, tolerance);
  EXPECT_TRUE(m.constraint_ok);
}

TEST(HangerTask, RailStopsAHookSlidingInAtRailHeight) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kHanger));
  plant.reset(1, 2);  // the rail 6 cm beside the start, on the side of the hook's opening
  const HangerGeometry g = make_default_task_config(TaskKind::kHanger).hanger;
  const double tolerance = plant.task().penetration_tolerance();
  // Come down beside the rail to the target height, then slide across towards the target:
  // the back prong meets the rail's side and must be stopped there.
  const Eigen::Vector3d beside(0.06, 0, 0.0);
  Eigen::VectorXd q = approach(plant, beside, 10);
  q = move_linear(plant, q, in_base(plant, beside), in_base(plant, {0, 0, 0.0}), 10);
  const Eigen::Vector3d hook = plant.target_frame().inverse() * plant.observe().points[0];
  // The back prong's outer face (at −(r + clearance + wire) in O) against the rail's surface.
  const double blocked_at = 2.0 * g.rail_radius + g.clearance + g.wire;
  EXPECT_GT(hook.x(), blocked_at - tolerance) << hook.transpose();
  const Metrics m = plant.metrics();
  EXPECT_LT(m.max_contact_depth_m, tolerance);
  EXPECT_FALSE(m.success);
}

TEST(Penetration, PointDepthInPrimitives) {
  Shape box = make_box({0.2, 0.4, 0.6}, Eigen::Isometry3d::Identity());
  EXPECT_DOUBLE_EQ(point_penetration(box, {0, 0, 0}), 0.1);
  EXPECT_NEAR(point_penetration(box, {0.05, 0, 0.29}), 0.01, 1e-12);
  EXPECT_EQ(point_penetration(box, {0.2, 0, 0}), 0.0);
  Shape cyl = make_cylinder(0.1, 0.4, Eigen::Isometry3d::Identity());
  EXPECT_NEAR(point_penetration(cyl, {0.08, 0, 0}), 0.02, 1e-12);
  EXPECT_EQ(point_penetration(cyl, {0.0, 0, 0.25}), 0.0);
  EXPECT_EQ(surface_samples(box).size(), 26u);
  for (const Eigen::Vector3d& p : surface_samples(cyl)) EXPECT_LT(point_penetration(cyl, p), 1e-12);
}

}  // namespace
}  // namespace gpsplace::sim
