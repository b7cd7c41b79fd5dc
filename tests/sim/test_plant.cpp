// The ODE plant: servo step response and limits, gravity under the servo, peg insertion
// (aligned slides to the bottom, misaligned is stopped by the block), determinism.
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "sim/plant.hpp"
#include "sim_test_util.hpp"

namespace gpsplace::sim {
namespace {

using testing::move_linear;
using testing::solve_ik;

PlantConfig fine_sampling_config() {
  PlantConfig pc;
  pc.control_period = 0.01;  // observe every 10 physics steps
  pc.horizon = 200;
  return pc;
}

TEST(Servo, StepResponseSettlesWithinTheVelocityLimit) {
  Plant plant(fine_sampling_config(), make_default_task_config(TaskKind::kPeg));
  plant.reset(0, 3);
  const Eigen::VectorXd vmax = plant.velocity_limits();
  Eigen::VectorXd cmd = plant.start_pose();
  cmd[0] += 0.5;   // shoulder pan: saturates at 2.0944 rad/s first
  cmd[5] -= 0.4;   // wrist 3
  double peak0 = 0.0, peak5 = 0.0;
  for (int k = 0; k < 100; ++k) {  // 1 s
    plant.step(cmd);
    const Observation o = plant.observe();
    peak0 = std::max(peak0, std::abs(o.qd[0]));
    peak5 = std::max(peak5, std::abs(o.qd[5]));
    for (int j = 0; j < 6; ++j) EXPECT_LE(std::abs(o.qd[j]), vmax[j] * (1 + 1e-6)) << "joint " << j;
  }
  EXPECT_NEAR(peak0, vmax[0], 1e-3 * vmax[0]);  // the velocity limit is reached, not exceeded
  const Observation o = plant.observe();
  EXPECT_LT((o.q - cmd).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT(o.qd.cwiseAbs().maxCoeff(), 1e-4);
}

TEST(Servo, ReachesMostOfAnIncrementWithinOneControlPeriod) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kPeg));
  plant.reset(0, 3);
  Eigen::VectorXd cmd = plant.start_pose();
  cmd[2] += 0.05;  // a typical GPS increment
  plant.step(cmd);
  // First order with gain 30 1/s: residual e^(−3) ≈ 5 % after 0.1 s.
  const double residual = std::abs(cmd[2] - plant.observe().q[2]) / 0.05;
  EXPECT_LT(residual, 0.07);
  EXPECT_GT(residual, 0.02);
}

TEST(Servo, GravityIsHeldAtTheStartPose) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kBook));
  plant.reset(0, 5);
  const Eigen::Vector3d flange0 = plant.observe().flange_pos;
  for (int k = 0; k < 20; ++k) plant.step(plant.start_pose());
  const Observation o = plant.observe();
  EXPECT_LT((o.q - plant.start_pose()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((o.flange_pos - flange0).norm(), 1e-6);
}

// The UR10 with the shoulder-lift effort limit lowered below the gravity torque it must hold
// (~100 N·m in the start pose): the servo may not exceed the limit, so the arm sinks.
TEST(Servo, RespectsTheEffortLimit) {
  std::ifstream in(GPSPLACE_SIM_MODELS_DIR "/ur10.urdf");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string urdf = buffer.str();
  const std::string needle = "velocity=\"2.0944\" effort=\"330\"";
  const size_t first = urdf.find(needle);
  const size_t second = urdf.find(needle, first + 1);  // shoulder_lift is the second joint
  ASSERT_NE(second, std::string::npos);
  urdf.replace(second, needle.size(), "velocity=\"2.0944\" effort=\"20\"");
  const std::string path = ::testing::TempDir() + "/ur10_weak_shoulder.urdf";
  std::ofstream(path) << urdf;
  PlantConfig weak;
  weak.urdf_path = path;
  Plant plant(weak, make_default_task_config(TaskKind::kPeg));
  plant.reset(0, 1);
  for (int k = 0; k < 5; ++k) plant.step(plant.start_pose());
  EXPECT_GT(std::abs(plant.observe().q[1] - plant.start_pose()[1]), 0.05);
}

TEST(PegTask, AlignedPegSlidesToTheBottom) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kPeg));
  for (int c = 0; c < 2; ++c) {
    plant.reset(c, 7);
    const Observation o = plant.observe();
    Eigen::VectorXd q = plant.start_pose();
    const Eigen::Vector3d start_offset = o.points[0] - plant.target_points()[0];
    q = move_linear(plant, q, start_offset, Eigen::Vector3d(0, 0, 0.08), 8);
    q = move_linear(plant, q, Eigen::Vector3d(0, 0, 0.08), Eigen::Vector3d(0, 0, -0.005), 10);
    plant.step(q);
    plant.step(q);
    const Eigen::Vector3d tip = plant.observe().points[0] - plant.target_points()[0];
    const Metrics m = plant.metrics();
    EXPECT_NEAR(tip.z(), 0.0, 1e-3) << "condition " << c;
    EXPECT_LT(m.max_contact_depth_m, 0.2 * 0.003);
    EXPECT_TRUE(m.constraint_ok);
    EXPECT_TRUE(m.success) << "placement error " << m.placement_error_m;
    EXPECT_LT(m.placement_error_m, 0.005);
  }
}

TEST(PegTask, MisalignedPegIsStoppedByTheBlock) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kPeg));
  plant.reset(0, 7);
  const double depth = make_default_task_config(TaskKind::kPeg).peg.depth;
  const double tolerance = 0.2 * 0.003;
  Eigen::VectorXd q = plant.start_pose();
  const Eigen::Vector3d off(0.0, 0.05, 0.0);  // the whole peg over the wall
  q = move_linear(plant, q, plant.observe().points[0] - plant.target_points()[0],
                  off + Eigen::Vector3d(0, 0, 0.08), 8);
  // Command the tip all the way to the hole's floor level, 5 cm into the block.
  for (int k = 1; k <= 12; ++k) {
    const double s = std::min(1.0, k / 10.0);
    q = solve_ik(plant, q, testing::shifted_targets(plant, off + Eigen::Vector3d(0, 0, 0.08 * (1 - s))), nullptr);
    plant.step(q);
    const Eigen::Vector3d tip = plant.observe().points[0] - plant.target_points()[0];
    EXPECT_GT(tip.z(), depth - tolerance) << "step " << k;
  }
  const Metrics m = plant.metrics();
  EXPECT_LT(m.max_contact_depth_m, tolerance);
  EXPECT_LT(m.max_geometric_penetration_m, tolerance);
  EXPECT_GT(m.placement_error_m, 0.04);
  // Stopped on the block beside the hole: the mean offset is the 5 cm sideways and the hole's
  // depth upwards, and no longer than the mean distance.
  EXPECT_NEAR(m.placement_offset_m.y(), off.y(), 0.01);
  EXPECT_GT(m.placement_offset_m.z(), depth - tolerance);
  EXPECT_LE(m.placement_offset_m.norm(), m.placement_error_m + 1e-12);
  EXPECT_FALSE(m.success);
}

std::vector<Eigen::VectorXd> random_commands(const Plant& plant, uint64_t seed, int steps) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.04);
  std::vector<Eigen::VectorXd> out;
  Eigen::VectorXd q = plant.start_pose();
  for (int k = 0; k < steps; ++k) {
    for (int j = 0; j < q.size(); ++j) q[j] += noise(rng);
    q[1] -= 0.01;  // drift downwards, into the block
    out.push_back(q);
  }
  return out;
}

std::vector<double> run_bits(Plant& plant, int condition, uint64_t seed,
                             const std::vector<Eigen::VectorXd>& cmds) {
  plant.reset(condition, seed);
  std::vector<double> trace;
  for (const Eigen::VectorXd& c : cmds) {
    plant.step(c);
    const Observation o = plant.observe();
    trace.insert(trace.end(), o.q.data(), o.q.data() + o.q.size());
    trace.insert(trace.end(), o.qd.data(), o.qd.data() + o.qd.size());
    for (const auto& p : o.points) trace.insert(trace.end(), p.data(), p.data() + 3);
  }
  return trace;
}

TEST(Determinism, SameSeedAndCommandsGiveTheSameBits) {
  for (TaskKind kind : {TaskKind::kPeg, TaskKind::kHanger}) {
    Plant a(PlantConfig{}, make_default_task_config(kind));
    Plant b(PlantConfig{}, make_default_task_config(kind));
    const std::vector<Eigen::VectorXd> cmds = random_commands(a, 99, 20);
    const std::vector<double> first = run_bits(a, 0, 42, cmds);
    run_bits(a, 1, 1, random_commands(a, 5, 5));  // a different episode in between
    const std::vector<double> again = run_bits(a, 0, 42, cmds);
    const std::vector<double> other = run_bits(b, 0, 42, cmds);
    ASSERT_EQ(first.size(), again.size());
    EXPECT_EQ(0, std::memcmp(first.data(), again.data(), first.size() * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(first.data(), other.data(), first.size() * sizeof(double)));
  }
}

TEST(Determinism, QuickStepIsDeterministicWhenSeeded) {
  PlantConfig pc;
  pc.step_method = StepMethod::kQuickStep;
  Plant a(pc, make_default_task_config(TaskKind::kPeg));
  const std::vector<Eigen::VectorXd> cmds = random_commands(a, 3, 10);
  const std::vector<double> first = run_bits(a, 0, 8, cmds);
  const std::vector<double> again = run_bits(a, 0, 8, cmds);
  EXPECT_EQ(0, std::memcmp(first.data(), again.data(), first.size() * sizeof(double)));
}

// Resets to `condition` and takes one control step towards the start pose plus `offsets` (rad
// per joint index), so that the arm is moving when observed.
Observation step_away_from_start(Plant& plant, int condition, const std::vector<std::pair<int, double>>& offsets) {
  plant.reset(condition, 1);
  Eigen::VectorXd cmd = plant.start_pose();
  for (const auto& [joint, offset] : offsets) cmd[joint] += offset;
  plant.step(cmd);
  return plant.observe();
}

TEST(Plant, ObservationIsConsistentWithKinematics) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kPeg));
  const Observation o = step_away_from_start(plant, 2, {{0, 0.1}, {4, -0.1}});
  const ChainModel& model = plant.model();
  const Eigen::Isometry3d fk = link_pose(model, o.q, model.tip_link);
  EXPECT_LT((fk.translation() - o.flange_pos).norm(), 1e-6);
  EXPECT_LT((fk.linear() - o.flange_rot).norm(), 1e-6);
  ASSERT_EQ(o.points.size(), 3u);
  const Eigen::Matrix3Xd jac = point_jacobian(model, o.q, find_link(model, model.tip_link),
                                              plant.object_points_in_flange()[0]);
  EXPECT_LT((jac * o.qd - o.point_vels[0]).norm(), 1e-5);
  EXPECT_EQ(plant.horizon(), 20);
  EXPECT_DOUBLE_EQ(plant.control_period(), 0.1);
  EXPECT_EQ(plant.num_conditions(), 4);
}

TEST(Plant, ObserveAtTheCurrentJointsMatchesTheObservation) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kPeg));
  const Observation o = step_away_from_start(plant, 1, {{1, 0.08}, {3, -0.05}});
  const Observation k = plant.observe_at(o.q, o.qd);
  EXPECT_EQ(k.q, o.q);
  EXPECT_EQ(k.qd, o.qd);
  EXPECT_LT((k.flange_pos - o.flange_pos).norm(), 1e-6);
  EXPECT_LT((k.flange_rot - o.flange_rot).norm(), 1e-6);
  EXPECT_LT((k.flange_lin_vel - o.flange_lin_vel).norm(), 1e-5);
  EXPECT_LT((k.flange_ang_vel - o.flange_ang_vel).norm(), 1e-5);
  ASSERT_EQ(k.points.size(), o.points.size());
  for (size_t i = 0; i < k.points.size(); ++i) {
    EXPECT_LT((k.points[i] - o.points[i]).norm(), 1e-6) << i;
    EXPECT_LT((k.point_vels[i] - o.point_vels[i]).norm(), 1e-5) << i;
  }
  // Elsewhere it is the kinematics of the requested joints, and the plant has not moved.
  Eigen::VectorXd q = o.q, qd = Eigen::VectorXd::Zero(o.q.size());
  q[0] += 0.05;
  qd[5] = 0.3;
  const Observation moved = plant.observe_at(q, qd);
  EXPECT_LT((moved.flange_pos - link_pose(plant.model(), q, plant.model().tip_link).translation()).norm(), 1e-12);
  EXPECT_GT((moved.flange_pos - o.flange_pos).norm(), 0.02);
  EXPECT_NEAR(moved.flange_ang_vel.norm(), 0.3, 1e-9);  // one joint turning: |ω| = |qd_5|
  EXPECT_EQ(plant.observe().q, o.q);
  EXPECT_THROW(plant.observe_at(q.head(3), qd), std::invalid_argument);
  q[2] = NAN;
  EXPECT_THROW(plant.observe_at(q, qd), std::invalid_argument);
}

TEST(Plant, ResetToAnyTargetMovesTheFixture) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kPeg));
  const Eigen::Vector3d target(-0.68, -0.12, 0.17);
  plant.reset_to_target(target, 0.0, 1);
  EXPECT_LT((plant.target_points()[0] - target).norm(), 1e-12);
  EXPECT_LT((plant.target_frame().translation() - target).norm(), 1e-12);
}

}  // namespace
}  // namespace gpsplace::sim
