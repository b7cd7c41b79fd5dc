// Visited states carried to other targets for the policy step (shifted_states.hpp): the object's
// points stand where they stood, moved by the target's shift, and move as they moved; the action
// map makes an increment move the points as it did at the visited state; a box of one point
// gives the visited states back; same seed, same states; input that does not fit is refused.
#include <cmath>

#include <gtest/gtest.h>

#include "gpsplace/state.hpp"
#include "plant_test_camera.hpp"
#include "sim/plant.hpp"
#include "train/rollout.hpp"
#include "train/shifted_states.hpp"
#include "visited_test_episode.hpp"

namespace gpsplace::host {
namespace {

constexpr int kShiftSteps = 4;

using ShiftSourceEpisode = test::VisitedEpisode;

// kShiftSteps observed steps of the arm moving away from its start pose, at condition 1.
ShiftSourceEpisode visit_condition_one(sim::Plant& plant) { return test::visit_condition_one(plant, kShiftSteps); }

// The 20 cm square around the episode's target, as Table VII's training targets span it.
TargetPositionBox shift_square_around(const Eigen::Vector3d& c, double half) {
  return target_position_box({c + Eigen::Vector3d(-half, -half, 0.0), c + Eigen::Vector3d(half, half, 0.0)}, 0.0);
}

Eigen::Vector3d point_of(const Eigen::MatrixXd& X, Eigen::Index row, int n, int k) {
  return X.row(row).segment<3>(2 * n + 3 * k).transpose();
}
Eigen::Vector3d point_velocity_of(const Eigen::MatrixXd& X, Eigen::Index row, int n, int k) {
  return X.row(row).segment<3>(2 * n + 9 + 3 * k).transpose();
}

TEST(ShiftedStates, TheObjectStandsAndMovesAsItDidShiftedByTheTarget) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  const ShiftSourceEpisode e = visit_condition_one(plant);
  const int n = plant.dofs();
  const ShiftedStates s =
      shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, shift_square_around(e.target, 0.1), e.target, 0.0, 3, 21);
  ASSERT_EQ(s.targets.size(), 3u);
  ASSERT_EQ(s.count(), 3u * kShiftSteps);  // the start pose's neighbourhood is reachable everywhere
  ASSERT_EQ(s.action_map.size(), s.count());
  ASSERT_EQ(s.observations.images.size(), e.log.images.size() * 3);
  const size_t image_bytes = 32 * 32 * 3;
  for (size_t i = 0; i < s.count(); ++i) {
    const Eigen::Index row = static_cast<Eigen::Index>(i);
    const int t = s.time_step[i];
    EXPECT_EQ(s.copy[i], static_cast<int>(i / kShiftSteps));
    EXPECT_EQ(t, static_cast<int>(i % kShiftSteps));
    const Eigen::Vector3d shift = s.targets[static_cast<size_t>(s.copy[i])] - e.target;
    EXPECT_LT(std::abs(shift.z()), 1e-12);
    EXPECT_LE(shift.head<2>().cwiseAbs().maxCoeff(), 0.2 + 1e-12);
    EXPECT_EQ((s.source_X.row(row) - e.X.row(t)).cwiseAbs().maxCoeff(), 0.0);
    for (int k = 0; k < 3; ++k) {
      // Where the points stand: solve_point_ik's residual (< 1 mm, float states).
      EXPECT_LT((point_of(s.X, row, n, k) - point_of(e.X, t, n, k) - shift).norm(), 1e-3) << i;
      // How they move: A maps the visited velocities onto the same point velocities.
      EXPECT_LT((point_velocity_of(s.X, row, n, k) - point_velocity_of(e.X, t, n, k)).norm(),
                1e-3 + 1e-2 * point_velocity_of(e.X, t, n, k).norm())
          << i;
    }
    // The arm stands elsewhere, the camera sees the fixture elsewhere.
    EXPECT_GT((s.X.row(row).head(n) - e.X.row(t).head(n)).cwiseAbs().maxCoeff(), 1e-3) << i;
    size_t differing = 0;
    for (size_t b = 0; b < image_bytes; ++b) {
      differing += s.observations.images[i * image_bytes + b] != e.log.images[t * image_bytes + b];
    }
    EXPECT_GT(differing, 0u) << i;
    // What the network reads is x'[0 : 2n].
    for (int j = 0; j < 2 * n; ++j) {
      EXPECT_EQ(s.observations.joint_info[i * 2 * n + j], static_cast<float>(s.X(row, j))) << i;
    }
  }
}

// The label u' = A u: an increment of the commanded joints moves the points at the shifted pose
// as u moved them at the visited one (first order in u; 0.02 rad here).
TEST(ShiftedStates, TheActionMapMovesThePointsAsTheVisitedIncrementDid) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  const ShiftSourceEpisode e = visit_condition_one(plant);
  const int n = plant.dofs();
  const ShiftedStates s =
      shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, shift_square_around(e.target, 0.1), e.target, 0.0, 2, 5);
  ASSERT_GT(s.count(), 0u);
  Eigen::VectorXd u(n);
  u << 0.02, -0.015, 0.01, 0.02, -0.01, 0.005;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  for (size_t i = 0; i < s.count(); ++i) {
    const Eigen::VectorXd q = e.X.row(s.time_step[i]).head(n).transpose();
    const Eigen::VectorXd q_shifted = s.X.row(static_cast<Eigen::Index>(i)).head(n).transpose();
    const Eigen::VectorXd u_shifted = s.action_map[i] * u;
    const std::vector<Eigen::Vector3d> a0 = plant.observe_at(q, zero).points, a1 = plant.observe_at(q + u, zero).points;
    const std::vector<Eigen::Vector3d> b0 = plant.observe_at(q_shifted, zero).points,
                                       b1 = plant.observe_at(q_shifted + u_shifted, zero).points;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d visited_move = a1[k] - a0[k], shifted_move = b1[k] - b0[k];
      EXPECT_GT(visited_move.norm(), 5e-3);  // the increment moves the points centimetres
      EXPECT_LT((shifted_move - visited_move).norm(), 0.05 * visited_move.norm()) << i << " point " << k;
    }
  }
}

TEST(ShiftedStates, ABoxOfOnePointGivesTheVisitedStatesBack) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  const ShiftSourceEpisode e = visit_condition_one(plant);
  const int n = plant.dofs();
  const ShiftedStates s =
      shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, shift_square_around(e.target, 1e-5), e.target, 0.0, 1, 3);
  ASSERT_EQ(s.count(), static_cast<size_t>(kShiftSteps));
  for (size_t i = 0; i < s.count(); ++i) {
    EXPECT_LT((s.X.row(static_cast<Eigen::Index>(i)) - e.X.row(static_cast<Eigen::Index>(i))).cwiseAbs().maxCoeff(),
              1e-4)
        << i;
    EXPECT_LT((s.action_map[i] - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff(), 1e-4) << i;
  }
}

TEST(ShiftedStates, TheSeedFixesTheTargetsAndBadInputIsRefused) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  ShiftSourceEpisode e = visit_condition_one(plant);
  const TargetPositionBox box = shift_square_around(e.target, 0.1);
  const ShiftedStates a = shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, box, e.target, 0.0, 2, 8);
  const ShiftedStates b = shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, box, e.target, 0.0, 2, 8);
  const ShiftedStates c = shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, box, e.target, 0.0, 2, 9);
  EXPECT_EQ(a.targets, b.targets);
  EXPECT_EQ(a.observations.images, b.observations.images);
  EXPECT_EQ(a.observations.joint_info, b.observations.joint_info);
  EXPECT_NE(a.targets, c.targets);
  EXPECT_EQ(shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, box, e.target, 0.0, 0, 8).count(), 0u);
  EXPECT_THROW(shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, box, e.target, 0.0, -1, 8),
               std::invalid_argument);
  EXPECT_THROW(shift_visited_states(plant, e.layout(), e.log, e.X.topRows(kShiftSteps - 1), kShiftSteps, box, e.target, 0.0, 1, 8),
               std::invalid_argument);
  EXPECT_THROW(shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps + 1, box, e.target, 0.0, 1, 8),
               std::invalid_argument);
  EXPECT_THROW(shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, TargetPositionBox{}, e.target, 0.0, 1, 8),
               std::invalid_argument);
  e.log.width = 16;
  EXPECT_THROW(shift_visited_states(plant, e.layout(), e.log, e.X, kShiftSteps, box, e.target, 0.0, 1, 8),
               std::invalid_argument);
}

// The Jacobian's columns are the points' velocities per unit joint rate: a small joint step
// moves the points by J dq.
TEST(ShiftedStates, ThePointJacobianMatchesFiniteDifferences) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  const int n = plant.dofs();
  const Eigen::VectorXd q = plant.start_pose(), zero = Eigen::VectorXd::Zero(n);
  const Eigen::MatrixXd jac = object_point_jacobian(plant, q);
  ASSERT_EQ(jac.rows(), 9);
  ASSERT_EQ(jac.cols(), n);
  constexpr double h = 1e-6;
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    const std::vector<Eigen::Vector3d> p = plant.observe_at(qp, zero).points, m = plant.observe_at(qm, zero).points;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(((p[k] - m[k]) / (2 * h) - jac.block<3, 1>(3 * k, j)).norm(), 1e-6) << j << " " << k;
    }
  }
}

}  // namespace
}  // namespace gpsplace::host
