// The evaluator's per-run entry and report summary (train/evaluate.hpp), shared by the TVLG and
// the CNN evaluators: what counts as a success, the units, the mean and rate over runs.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "train/evaluate.hpp"
#include "train/rollout.hpp"

namespace gpsplace::host {
namespace {

Rollout finished_episode(double error_m, bool success, bool finite) {
  Rollout r;
  r.final_metrics.placement_error_m = error_m;
  r.final_metrics.success = success;
  r.final_metrics.constraint_ok = success;
  r.finite = finite;
  r.setpoints = Eigen::MatrixXd::Constant(3, 2, 0.25);
  return r;
}

TEST(EvalReport, RunEntryInCentimetresAndDegrees) {
  Rollout r = finished_episode(0.0042, true, true);
  r.final_metrics.attitude_error_rad = -M_PI / 6;
  const Eigen::Vector3d target(-0.7, -0.16, 0.17);
  const EvalRun run = eval_run_of(3, target, r);
  EXPECT_EQ(run.condition, 3);
  EXPECT_EQ(run.target, target);
  EXPECT_DOUBLE_EQ(run.placement_error_cm, 0.42);
  ASSERT_TRUE(run.has_attitude);
  EXPECT_NEAR(run.attitude_error_deg, 30.0, 1e-12);  // magnitude
  EXPECT_TRUE(run.success);
  EXPECT_TRUE(run.constraint_ok);
  EXPECT_EQ(run.setpoints, r.setpoints);
  // Within the tolerance but pressed 2.5 mm into the fixture: no success, and the JSON says why.
  Rollout pressed = finished_episode(0.0042, false, true);
  pressed.final_metrics.placement_offset_m = Eigen::Vector3d(0.001, -0.002, 0.0035);
  pressed.final_metrics.max_contact_depth_m = 0.0011;
  pressed.final_metrics.max_geometric_penetration_m = 0.0025;
  pressed.final_metrics.corridor_ok = true;
  EvalReport report;
  report.task = "peg";
  report.runs.push_back(eval_run_of(1, target, pressed));
  finish_eval_report(&report);
  const nlohmann::json j = nlohmann::json::parse(eval_report_json(report));
  const nlohmann::json& e = j["runs"][0];
  EXPECT_FALSE(e["success"].get<bool>());
  EXPECT_FALSE(e["constraint_ok"].get<bool>());
  EXPECT_TRUE(e["corridor_ok"].get<bool>());
  EXPECT_NEAR(e["max_contact_depth_mm"].get<double>(), 1.1, 1e-12);
  EXPECT_NEAR(e["max_penetration_mm"].get<double>(), 2.5, 1e-12);
  EXPECT_NEAR(e["placement_error_cm"].get<double>(), 0.42, 1e-12);
  ASSERT_EQ(e["placement_offset_cm"].size(), 3u);
  EXPECT_NEAR(e["placement_offset_cm"][0].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(e["placement_offset_cm"][1].get<double>(), -0.2, 1e-12);
  EXPECT_NEAR(e["placement_offset_cm"][2].get<double>(), 0.35, 1e-12);
  EXPECT_FALSE(eval_run_of(0, target, finished_episode(0.001, true, true)).has_attitude);
}

// The object's path (Rollout::offset_m, distance_m) in cm per state, and its CSV.
TEST(EvalReport, ObjectPathInCentimetresPerState) {
  Rollout r = finished_episode(0.0042, true, true);
  r.offset_m = {Eigen::Vector3d(0.10, -0.02, 0.30), Eigen::Vector3d(0.01, 0.0, 0.05),
                Eigen::Vector3d(-0.001, 0.002, 0.0005)};
  r.distance_m = {0.32, 0.051, 0.0042};
  EvalReport report;
  report.runs.push_back(eval_run_of(2, Eigen::Vector3d::Zero(), r));
  report.runs.push_back(eval_run_of(0, Eigen::Vector3d::Zero(), r));
  const Eigen::MatrixXd& path = report.runs[0].object_path_cm;
  ASSERT_EQ(path.rows(), 3);
  ASSERT_EQ(path.cols(), 4);
  EXPECT_NEAR(path(0, 0), 10.0, 1e-12);
  EXPECT_NEAR(path(0, 2), 30.0, 1e-12);
  EXPECT_NEAR(path(2, 1), 0.2, 1e-12);
  EXPECT_NEAR(path(2, 3), 0.42, 1e-12);
  const std::string csv = object_path_csv(report);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "run,condition,t,dx_cm,dy_cm,dz_cm,distance_cm");
  EXPECT_NE(csv.find("\n0,2,0,10,-2,30,32\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n1,0,2,-0.1,0.2,0.05,0.42\n"), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);  // header and 2 runs × 3 states
}

TEST(EvalReport, AnEpisodeWithNonFiniteValuesIsNoSuccess) {
  const EvalRun run = eval_run_of(0, Eigen::Vector3d::Zero(), finished_episode(0.001, true, false));
  EXPECT_FALSE(run.success);
}

TEST(EvalReport, MeanAndSuccessRateOverTheRuns) {
  EvalReport report;
  finish_eval_report(&report);
  EXPECT_EQ(report.mean_placement_error_cm, 0.0);  // no runs: zeros, not NaN
  EXPECT_EQ(report.success_rate, 0.0);
  for (double e : {0.002, 0.004, 0.03, 0.006}) {
    report.runs.push_back(eval_run_of(0, Eigen::Vector3d::Zero(), finished_episode(e, e < 0.01, true)));
  }
  finish_eval_report(&report);
  EXPECT_NEAR(report.mean_placement_error_cm, 1.05, 1e-12);
  EXPECT_DOUBLE_EQ(report.success_rate, 0.75);
  finish_eval_report(&report);  // idempotent
  EXPECT_NEAR(report.mean_placement_error_cm, 1.05, 1e-12);
}

}  // namespace
}  // namespace gpsplace::host
