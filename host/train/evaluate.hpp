#pragma once
// `gpsplace eval`: runs a blob's controllers on the plant, noise-free by default, and reports
// the paper's metrics per run (placement error in cm, book attitude error in degrees, success
// by the task's constraint and tolerance).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gpsplace/blob_view.hpp"
#include "sim/plant.hpp"
#include "sim/scene_config.hpp"

namespace gpsplace::host {

struct EvalRun {
  int condition = 0;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // anchor target, base frame, m
  double placement_error_cm = 0.0;
  Eigen::Vector3d placement_offset_cm = Eigen::Vector3d::Zero();  // sim::Metrics::placement_offset_m
  bool has_attitude = false;
  double attitude_error_deg = 0.0;
  bool success = false;
  bool constraint_ok = false;
  // Behind constraint_ok (sim::Metrics): the deepest object-fixture contact and the deepest
  // object point inside a fixture over the episode (mm), and whether the object ends inside
  // its corridor. A run can end within the tolerance and still fail on them (pressed in).
  double max_contact_depth_mm = 0.0;
  double max_penetration_mm = 0.0;
  bool corridor_ok = false;
  Eigen::MatrixXd setpoints;  // T×n, as commanded
  // (T+1)×4 over the states x_0 … x_T: the object points' mean offset from their targets
  // (x, y, z, base frame) and their mean distance, cm (Rollout::offset_m, distance_m)
  Eigen::MatrixXd object_path_cm;
};

struct EvalReport {
  std::string task;
  std::string policy = "lg";
  std::vector<EvalRun> runs;
  double mean_placement_error_cm = 0.0;
  double success_rate = 0.0;
};

struct EvalOptions {
  std::vector<int> conditions;  // empty = every condition of the blob
  int runs = 1;
  bool noise = false;
  uint64_t seed = 1;
};

// Throws std::runtime_error when the blob does not fit the plant (dims, horizon, or condition
// targets that differ from the plant's: a blob trained for another task or config).
// Condition m's targets in the blob's metadata equal the task config's (to float32 round-off);
// throws std::runtime_error naming the condition otherwise, or when m is out of the plant's
// range. A blob without metadata for m passes. Resets the plant to condition m.
void check_blob_condition_target(const BlobView& blob, sim::Plant& plant, int m);

EvalReport evaluate_tvlg(const BlobView& blob, const sim::PlantConfig& plant_config,
                         const sim::TaskConfig& task_config, const EvalOptions& options);

struct Rollout;  // train/rollout.hpp

// The report's entry for one episode: final error (cm) and attitude error (deg), success only
// when every value of the episode was finite, and the setpoints as commanded.
EvalRun eval_run_of(int condition, const Eigen::Vector3d& target, const Rollout& rollout);

// Fills the report's mean placement error and success rate from its runs (0 when it has none).
void finish_eval_report(EvalReport* report);

// The JSON object of the report (schema in the README).
std::string eval_report_json(const EvalReport& report);

// One row per control step: "run,t,q1,...,qn" with %.9g (the HIL harness writes the same rows).
std::string setpoint_trace_csv(const std::vector<Eigen::MatrixXd>& setpoints_per_run);

// One row per state x_0 … x_T of every run, after a header:
// "run,condition,t,dx_cm,dy_cm,dz_cm,distance_cm" (EvalRun::object_path_cm, %.6g).
std::string object_path_csv(const EvalReport& report);

}  // namespace gpsplace::host
