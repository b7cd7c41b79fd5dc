#include "train/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sim/plant.hpp"
#include "train/rollout.hpp"

namespace gpsplace::host {

namespace {

void check_blob_matches_plant(const BlobView& blob, sim::Plant& plant) {
  if (blob.tvlg.conditions == 0) throw std::runtime_error("the blob has no TVLG controller section");
  if (static_cast<int>(blob.tvlg.action_dim) != plant.dofs()) {
    throw std::runtime_error("the blob's controllers have dU=" + std::to_string(blob.tvlg.action_dim) +
                             " but the arm has " + std::to_string(plant.dofs()) + " joints");
  }
  if (static_cast<int>(blob.tvlg.horizon) < plant.horizon()) {
    throw std::runtime_error("the blob's controllers have T=" + std::to_string(blob.tvlg.horizon) +
                             " steps, the task needs " + std::to_string(plant.horizon()));
  }
  if (blob.metadata.conditions != blob.tvlg.conditions) {
    throw std::runtime_error("the blob has no condition metadata for its controllers");
  }
  if (static_cast<int>(blob.tvlg.conditions) != plant.num_conditions()) {
    throw std::runtime_error("the blob has " + std::to_string(blob.tvlg.conditions) +
                             " conditions, the task config has " + std::to_string(plant.num_conditions()));
  }
  for (int m = 0; m < plant.num_conditions(); ++m) check_blob_condition_target(blob, plant, m);
}

}  // namespace

void check_blob_condition_target(const BlobView& blob, sim::Plant& plant, int m) {
  constexpr double kTargetMatchTolerance = 1e-5;  // m: float32 round-off of the blob's targets
  if (m < 0 || m >= plant.num_conditions()) {
    throw std::runtime_error("condition " + std::to_string(m) + " is out of range [0, " +
                             std::to_string(plant.num_conditions() - 1) + "]");
  }
  if (blob.metadata.conditions == 0 || static_cast<uint32_t>(m) >= blob.metadata.conditions) return;
  plant.reset(m, 0);
  const auto targets = plant.target_points();
  const uint32_t P = blob.metadata.points;
  if (targets.size() != P) throw std::runtime_error("the blob's object has a different number of points");
  const float* rec = blob.metadata.records + static_cast<size_t>(m) * (3 * P + 1);
  for (uint32_t i = 0; i < P; ++i)
    for (int c = 0; c < 3; ++c)
      if (std::fabs(rec[3 * i + c] - targets[i][c]) > kTargetMatchTolerance) {
        throw std::runtime_error("condition " + std::to_string(m) +
                                 ": the blob's target differs from the task config's — was it trained for "
                                 "another task or config?");
      }
}

EvalReport evaluate_tvlg(const BlobView& blob, const sim::PlantConfig& plant_config,
                         const sim::TaskConfig& task_config, const EvalOptions& options) {
  sim::Plant plant(plant_config, task_config);
  check_blob_matches_plant(blob, plant);
  EvalReport report;
  report.task = sim::task_name(task_config.kind);
  std::vector<int> conditions = options.conditions;
  if (conditions.empty()) {
    for (int m = 0; m < plant.num_conditions(); ++m) conditions.push_back(m);
  }
  for (int m : conditions) {
    if (m < 0 || m >= plant.num_conditions()) {
      throw std::runtime_error("condition " + std::to_string(m) + " is out of range [0, " +
                               std::to_string(plant.num_conditions() - 1) + "]");
    }
  }
  for (int m : conditions) {
    for (int r = 0; r < options.runs; ++r) {
      EpisodeStart start;
      start.condition = m;
      const Rollout ro = run_tvlg_episode(plant, blob, start, static_cast<uint32_t>(m), options.noise,
                                          episode_seed(options.seed, 0, m, r));
      report.runs.push_back(eval_run_of(m, plant.condition(m).target, ro));
    }
  }
  finish_eval_report(&report);
  return report;
}

EvalRun eval_run_of(int condition, const Eigen::Vector3d& target, const Rollout& rollout) {
  const sim::Metrics& m = rollout.final_metrics;
  EvalRun run;
  run.condition = condition;
  run.target = target;
  run.placement_error_cm = 100.0 * m.placement_error_m;
  run.placement_offset_cm = 100.0 * m.placement_offset_m;
  run.has_attitude = m.attitude_error_rad.has_value();
  if (run.has_attitude) run.attitude_error_deg = std::fabs(*m.attitude_error_rad) * 180.0 / M_PI;
  run.success = m.success && rollout.finite;
  run.constraint_ok = m.constraint_ok;
  run.max_contact_depth_mm = 1000.0 * m.max_contact_depth_m;
  run.max_penetration_mm = 1000.0 * m.max_geometric_penetration_m;
  run.corridor_ok = m.corridor_ok;
  run.setpoints = rollout.setpoints;
  const size_t states = std::min(rollout.offset_m.size(), rollout.distance_m.size());
  run.object_path_cm.resize(static_cast<Eigen::Index>(states), 4);
  for (size_t t = 0; t < states; ++t) {
    const auto row = static_cast<Eigen::Index>(t);
    run.object_path_cm.block<1, 3>(row, 0) = 100.0 * rollout.offset_m[t].transpose();
    run.object_path_cm(row, 3) = 100.0 * rollout.distance_m[t];
  }
  return run;
}

void finish_eval_report(EvalReport* report) {
  report->mean_placement_error_cm = 0.0;
  report->success_rate = 0.0;
  if (report->runs.empty()) return;
  int successes = 0;
  for (const EvalRun& run : report->runs) {
    report->mean_placement_error_cm += run.placement_error_cm;
    successes += run.success ? 1 : 0;
  }
  const double count = static_cast<double>(report->runs.size());
  report->mean_placement_error_cm /= count;
  report->success_rate = successes / count;
}

std::string eval_report_json(const EvalReport& report) {
  nlohmann::json runs = nlohmann::json::array();
  for (const EvalRun& r : report.runs) {
    nlohmann::json j;
    j["condition"] = r.condition;
    j["target"] = {r.target[0], r.target[1], r.target[2]};
    j["placement_error_cm"] = r.placement_error_cm;
    j["placement_offset_cm"] = {r.placement_offset_cm[0], r.placement_offset_cm[1], r.placement_offset_cm[2]};
    j["attitude_error_deg"] = r.has_attitude ? nlohmann::json(r.attitude_error_deg) : nlohmann::json(nullptr);
    j["success"] = r.success;
    j["constraint_ok"] = r.constraint_ok;
    j["max_contact_depth_mm"] = r.max_contact_depth_mm;
    j["max_penetration_mm"] = r.max_penetration_mm;
    j["corridor_ok"] = r.corridor_ok;
    runs.push_back(j);
  }
  nlohmann::json out;
  out["task"] = report.task;
  out["policy"] = report.policy;
  out["runs"] = runs;
  out["mean_placement_error_cm"] = report.mean_placement_error_cm;
  out["success_rate"] = report.success_rate;
  return out.dump();
}

std::string object_path_csv(const EvalReport& report) {
  std::string out = "run,condition,t,dx_cm,dy_cm,dz_cm,distance_cm\n";
  char buf[160];
  for (size_t run = 0; run < report.runs.size(); ++run) {
    const EvalRun& r = report.runs[run];
    for (Eigen::Index t = 0; t < r.object_path_cm.rows(); ++t) {
      const auto p = r.object_path_cm.row(t);
      std::snprintf(buf, sizeof buf, "%zu,%d,%ld,%.6g,%.6g,%.6g,%.6g\n", run, r.condition, static_cast<long>(t), p(0),
                    p(1), p(2), p(3));
      out += buf;
    }
  }
  return out;
}

std::string setpoint_trace_csv(const std::vector<Eigen::MatrixXd>& setpoints_per_run) {
  std::string out;
  char buf[64];
  for (size_t run = 0; run < setpoints_per_run.size(); ++run) {
    const Eigen::MatrixXd& s = setpoints_per_run[run];
    for (Eigen::Index t = 0; t < s.rows(); ++t) {
      std::snprintf(buf, sizeof buf, "%zu,%ld", run, static_cast<long>(t));
      out += buf;
      for (Eigen::Index j = 0; j < s.cols(); ++j) {
        std::snprintf(buf, sizeof buf, ",%.9g", s(t, j));
        out += buf;
      }
      out += "\n";
    }
  }
  return out;
}

}  // namespace gpsplace::host
