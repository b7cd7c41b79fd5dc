#include "train/run_directory.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "blob/blob_writer.hpp"
#include "sim/scene_config.hpp"

namespace gpsplace::host {

void write_text_file_atomic(const std::string& path, const std::string& text) {
  write_blob_file_atomic(path, std::vector<uint8_t>(text.begin(), text.end()));
}

RunDirectory::RunDirectory(std::string dir, std::string blob_name, int conditions) : dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error(dir_ + ": cannot create the output directory: " + ec.message());
  blob_path_ = dir_ + "/" + blob_name;
  log_.open(dir_ + "/log.csv", std::ios::trunc);
  if (!log_) throw std::runtime_error(dir_ + "/log.csv: cannot write");
  log_ << "iteration,samples,mean_cost";
  for (int m = 0; m < conditions; ++m) {
    log_ << ",dist_cm_" << m << ",eval_dist_cm_" << m << ",kl_" << m << ",eta_" << m << ",step_mult_" << m;
  }
  log_ << ",seconds_sampling,seconds_dynamics,seconds_traj_opt\n";
  log_.flush();
}

void RunDirectory::record_iteration(const IterationStats& s, const std::vector<uint8_t>& blob) {
  write_blob_file_atomic(blob_path_, blob);
  char buf[128];
  std::snprintf(buf, sizeof buf, "%d,%d,%.9g", s.iteration, s.samples_so_far, s.mean_cost);
  log_ << buf;
  for (const auto& c : s.conditions) {
    std::snprintf(buf, sizeof buf, ",%.6f,%.6f,%.6g,%.6g,%.6g", c.mean_final_distance_cm,
                  c.noiseless_final_distance_cm, c.kl, c.eta, c.step_mult);
    log_ << buf;
  }
  std::snprintf(buf, sizeof buf, ",%.4f,%.4f,%.4f\n", s.seconds_sampling, s.seconds_dynamics,
                s.seconds_traj_opt);
  log_ << buf;
  log_.flush();
}

void RunDirectory::write_summary(const TrainConfig& config, const TrainResult& result, double wall_seconds) {
  nlohmann::json j;
  j["task"] = sim::task_name(config.task.kind);
  j["config"] = config.source_file;
  j["seed"] = config.seed;
  j["iterations_completed"] = result.history.size();
  j["samples_per_condition"] = config.samples_per_condition;
  j["stopped_early"] = result.stopped_early;
  j["error"] = result.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(result.error);
  j["wall_seconds"] = wall_seconds;
  j["blob"] = blob_path_;
  if (!result.history.empty()) {
    const IterationStats& last = result.history.back();
    nlohmann::json conds = nlohmann::json::array();
    for (size_t m = 0; m < last.conditions.size(); ++m) {
      // Samples per condition until the noiseless controller first met the constraint and the
      // tolerance (the paper's "controller that satisfies the constraints after 35 samples").
      nlohmann::json first = nullptr;
      for (const auto& it : result.history) {
        if (it.conditions[m].noiseless_success) {
          first = it.samples_so_far - config.samples_per_condition;
          break;
        }
      }
      nlohmann::json final_distance = nullptr, final_success = nullptr;
      if (m < result.final_distance_cm.size()) {
        final_distance = result.final_distance_cm[m];
        final_success = static_cast<bool>(result.final_success[m]);
      }
      conds.push_back({{"condition", m},
                       {"final_distance_cm", final_distance},
                       {"final_success", final_success},
                       {"samples_until_success", first}});
    }
    j["conditions"] = conds;
    double sampling = 0, dynamics = 0, traj = 0;
    for (const auto& it : result.history) {
      sampling += it.seconds_sampling;
      dynamics += it.seconds_dynamics;
      traj += it.seconds_traj_opt;
    }
    j["cpu_seconds"] = {{"sampling", sampling}, {"dynamics", dynamics}, {"traj_opt", traj}};
  }
  write_text_file_atomic(dir_ + "/summary.json", j.dump(2) + "\n");
}

}  // namespace gpsplace::host
