// States the simulator places around a visited trajectory for the policy step
// (perturbed_states.hpp): with σ = 0 they are the visited states themselves, as the runtime
// built them; with σ > 0 the joints spread by σ; same seed, same states; a log that does not
// fit the plant is refused.
#include <cmath>

#include <gtest/gtest.h>

#include "gpsplace/state.hpp"
#include "plant_test_camera.hpp"
#include "sim/plant.hpp"
#include "train/perturbed_states.hpp"
#include "train/rollout.hpp"
#include "visited_test_episode.hpp"

namespace gpsplace::host {
namespace {

constexpr int kSteps = 3;

using test::VisitedEpisode;

// kSteps observed steps of the arm moving away from its start pose.
VisitedEpisode visit(sim::Plant& plant) { return test::visit_condition_one(plant, kSteps); }

TEST(PerturbedStates, ZeroSigmaGivesTheVisitedStates) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  const VisitedEpisode e = visit(plant);
  const PerturbedStates p =
      perturb_visited_states(plant, e.layout(), e.log, kSteps, PerturbedStateConfig{2, 0.0, 0.0}, 7);
  ASSERT_EQ(p.count(), 2u * kSteps);
  ASSERT_EQ(p.X.rows(), 2 * kSteps);
  ASSERT_EQ(p.observations.images.size(), e.log.images.size() * 2);
  ASSERT_EQ(p.observations.joint_info.size(), e.log.joint_info.size() * 2);
  const size_t J = 12, image_bytes = 32 * 32 * 3;
  for (size_t i = 0; i < p.count(); ++i) {
    const int t = p.time_step[i];
    EXPECT_EQ(t, static_cast<int>(i / 2));
    // Kinematics against ODE's bodies: the points agree to ~1e-6 m, their velocities to ~1e-5.
    EXPECT_LT((p.X.row(static_cast<Eigen::Index>(i)) - e.X.row(t)).cwiseAbs().maxCoeff(), 1e-4) << i;
    for (size_t j = 0; j < J; ++j) EXPECT_EQ(p.observations.joint_info[i * J + j], e.log.joint_info[t * J + j]);
    size_t differing = 0;
    for (size_t b = 0; b < image_bytes; ++b) {
      differing += p.observations.images[i * image_bytes + b] != e.log.images[t * image_bytes + b];
    }
    EXPECT_LT(differing, image_bytes / 50) << i;
  }
}

// A log of what a cnn.robot_input: state network reads (J = dX: all of x) gives perturbed
// observations that are all of x' too: the rows of X in float, q' and qd' from the log's first
// 2n entries.
TEST(PerturbedStates, AStateLogGivesTheWholeStateOfEachPerturbedState) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  VisitedEpisode e = visit(plant);
  const int n = plant.dofs();
  const size_t dX = e.layout().state_dim;
  std::vector<float> state_info;
  for (int t = 0; t < kSteps; ++t)
    for (size_t i = 0; i < dX; ++i) state_info.push_back(static_cast<float>(e.X(t, static_cast<Eigen::Index>(i))));
  e.log.joint_info = state_info;
  e.log.joint_dim = static_cast<int>(dX);
  const PerturbedStates p =
      perturb_visited_states(plant, e.layout(), e.log, kSteps, PerturbedStateConfig{2, 0.01, 0.05}, 5);
  ASSERT_EQ(p.observations.joint_dim, static_cast<int>(dX));
  ASSERT_EQ(p.observations.joint_info.size(), p.count() * dX);
  double moved = 0.0;
  for (size_t i = 0; i < p.count(); ++i) {
    for (size_t k = 0; k < dX; ++k) {
      EXPECT_EQ(p.observations.joint_info[i * dX + k], static_cast<float>(p.X(static_cast<Eigen::Index>(i), k))) << i;
    }
    for (int j = 0; j < n; ++j) moved += std::abs(p.X(static_cast<Eigen::Index>(i), j) - e.X(p.time_step[i], j));
  }
  EXPECT_GT(moved, 0.0);  // σ_q > 0: the joints (and with them the points) moved
  // A log whose J is neither 2n nor dX is refused.
  e.log.joint_dim = static_cast<int>(dX) - 1;
  e.log.joint_info.resize(static_cast<size_t>(kSteps) * (dX - 1));
  EXPECT_THROW(perturb_visited_states(plant, e.layout(), e.log, kSteps, PerturbedStateConfig{1, 0.01, 0.05}, 1),
               std::invalid_argument);
}

// A log of a network with the phase input (J = 2n + 1, the step's phase last) gives perturbed
// observations that are [q', qd'] and the visited step's phase.
TEST(PerturbedStates, APhaseLogKeepsTheVisitedStepsPhase) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  VisitedEpisode e = visit(plant);
  const size_t n2 = 2 * static_cast<size_t>(plant.dofs()), J = n2 + 1;
  std::vector<float> phase_info;
  for (int t = 0; t < kSteps; ++t) {
    phase_info.insert(phase_info.end(), e.log.joint_info.begin() + t * n2, e.log.joint_info.begin() + (t + 1) * n2);
    phase_info.push_back(0.25f * static_cast<float>(t + 1));
  }
  e.log.joint_info = phase_info;
  e.log.joint_dim = static_cast<int>(J);
  e.log.phase_input = true;
  const PerturbedStates p =
      perturb_visited_states(plant, e.layout(), e.log, kSteps, PerturbedStateConfig{2, 0.01, 0.05}, 9);
  ASSERT_EQ(p.observations.joint_dim, static_cast<int>(J));
  EXPECT_TRUE(p.observations.phase_input);
  ASSERT_EQ(p.observations.joint_info.size(), p.count() * J);
  for (size_t i = 0; i < p.count(); ++i) {
    EXPECT_EQ(p.observations.joint_info[i * J + n2], 0.25f * static_cast<float>(p.time_step[i] + 1)) << i;
    EXPECT_EQ(p.observations.joint_info[i * J], static_cast<float>(p.X(static_cast<Eigen::Index>(i), 0))) << i;
  }
  // Without the flag the same J (2n + 1) is neither 2n nor dX: refused.
  e.log.phase_input = false;
  EXPECT_THROW(perturb_visited_states(plant, e.layout(), e.log, kSteps, PerturbedStateConfig{1, 0.01, 0.05}, 1),
               std::invalid_argument);
}

TEST(PerturbedStates, JointsSpreadBySigmaAndTheSeedFixesThem) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  const VisitedEpisode e = visit(plant);
  const PerturbedStateConfig config{100, 0.02, 0.1};
  const PerturbedStates p = perturb_visited_states(plant, e.layout(), e.log, kSteps, config, 11);
  const int n = 6;
  double sq = 0.0, sqd = 0.0;
  for (size_t i = 0; i < p.count(); ++i) {
    const int t = p.time_step[i];
    for (int j = 0; j < n; ++j) {
      const double dq = p.observations.joint_info[i * 2 * n + j] - e.log.joint_info[t * 2 * n + j];
      const double dqd = p.observations.joint_info[i * 2 * n + n + j] - e.log.joint_info[t * 2 * n + n + j];
      sq += dq * dq;
      sqd += dqd * dqd;
      // The state is the kinematics of the perturbed joints: x starts with [q'; qd'].
      EXPECT_FLOAT_EQ(static_cast<float>(p.X(static_cast<Eigen::Index>(i), j)), p.observations.joint_info[i * 2 * n + j]);
    }
  }
  const double draws = static_cast<double>(p.count()) * n;  // 1800
  EXPECT_NEAR(std::sqrt(sq / draws), 0.02, 0.002);
  EXPECT_NEAR(std::sqrt(sqd / draws), 0.1, 0.01);
  const PerturbedStates again = perturb_visited_states(plant, e.layout(), e.log, kSteps, config, 11);
  EXPECT_EQ(again.observations.joint_info, p.observations.joint_info);
  EXPECT_EQ(again.observations.images, p.observations.images);
  const PerturbedStates other = perturb_visited_states(plant, e.layout(), e.log, kSteps, config, 12);
  EXPECT_NE(other.observations.joint_info, p.observations.joint_info);
}

TEST(PerturbedStates, ALogThatDoesNotFitThePlantIsRefused) {
  sim::Plant plant(test::small_camera_plant_config(), sim::make_default_task_config(sim::TaskKind::kPeg));
  VisitedEpisode e = visit(plant);
  EXPECT_THROW(perturb_visited_states(plant, e.layout(), e.log, kSteps + 1, PerturbedStateConfig{1, 0.01, 0.05}, 1),
               std::invalid_argument);
  e.log.width = 16;
  EXPECT_THROW(perturb_visited_states(plant, e.layout(), e.log, kSteps, PerturbedStateConfig{1, 0.01, 0.05}, 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace gpsplace::host
