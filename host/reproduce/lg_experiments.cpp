#include "reproduce/lg_experiments.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

namespace gpsplace::host {

namespace {

int lg_seeds_for(const ReproduceOptions& o) { return o.quick ? 1 : 5; }

std::string base_config(const ReproduceOptions& o, const std::string& task) {
  return o.config_dir + "/" + task + ".yaml";
}

// The task's config with the run's weights, seed and iteration count; one worker thread, since
// runs execute in parallel as processes.
void write_run_config(const ReproduceOptions& o, const LgRun& run) {
  YAML::Node doc = YAML::LoadFile(base_config(o, run.task));
  doc["cost"]["weights"] = run.weights;
  doc["train"]["seed"] = run.seed;
  doc["train"]["threads"] = 1;
  if (run.iterations > 0) doc["train"]["iterations"] = run.iterations;
  // Relative paths in the base config (plant.urdf) stay relative to the base config's folder.
  if (doc["plant"] && doc["plant"]["urdf"]) {
    const std::filesystem::path urdf = doc["plant"]["urdf"].as<std::string>();
    if (urdf.is_relative()) doc["plant"]["urdf"] = (std::filesystem::path(o.config_dir) / urdf).string();
  }
  std::filesystem::create_directories(run.dir);
  std::ofstream(run.dir + "/config.yaml") << doc << "\n";
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

void read_run_results(LgRun& run, int samples_per_condition) {
  const nlohmann::json eval = nlohmann::json::parse(std::ifstream(run.dir + "/eval.json"));
  for (const auto& r : eval["runs"]) {
    run.final_error_cm.push_back(r["placement_error_cm"].get<double>());
    run.final_success.push_back(r["success"].get<bool>());
    if (!r["attitude_error_deg"].is_null()) run.final_attitude_deg.push_back(r["attitude_error_deg"].get<double>());
  }
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(run.dir + "/summary.json"));
  run.wall_seconds = summary["wall_seconds"].get<double>();
  for (const auto& c : summary["conditions"]) {
    run.samples_until_success.push_back(c["samples_until_success"].is_null() ? -1 : c["samples_until_success"].get<int>());
  }
  std::ifstream log(run.dir + "/log.csv");
  std::string line;
  std::getline(log, line);
  const std::vector<std::string> header = split_csv_line(line);
  std::vector<size_t> eval_columns;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i].rfind("eval_dist_cm_", 0) == 0) eval_columns.push_back(i);
  }
  int iteration = 0;
  while (std::getline(log, line)) {
    const std::vector<std::string> cells = split_csv_line(line);
    std::vector<double> row;
    for (size_t c : eval_columns) row.push_back(std::stod(cells.at(c)));
    run.eval_curve_cm.push_back(row);
    run.samples_per_iteration.push_back(samples_per_condition * iteration);
    ++iteration;
  }
  // The final controllers, after the last iteration's update.
  run.eval_curve_cm.push_back(run.final_error_cm);
  run.samples_per_iteration.push_back(samples_per_condition * iteration);
}

}  // namespace

std::string config_weights(const ReproduceOptions& o, const std::string& task) {
  const YAML::Node doc = YAML::LoadFile(base_config(o, task));
  if (doc["cost"] && doc["cost"]["weights"]) return doc["cost"]["weights"].as<std::string>();
  return "paper";
}

bool experiment_selected(const ReproduceOptions& o, const std::string& name) {
  return o.only.empty() || std::find(o.only.begin(), o.only.end(), name) != o.only.end();
}

std::vector<LgRun> plan_lg_runs(const ReproduceOptions& o) {
  std::vector<std::pair<std::string, std::string>> variants;  // (task, weights)
  auto want = [&](const std::string& task, const std::string& weights) {
    const auto v = std::make_pair(task, weights);
    if (std::find(variants.begin(), variants.end(), v) == variants.end()) variants.push_back(v);
  };
  if (experiment_selected(o, "table2")) {
    want("peg", "constant");
    want("peg", "linear");
    want("peg", "paper");
  }
  auto as_shipped = [&](const std::string& task) { want(task, config_weights(o, task)); };
  if (experiment_selected(o, "fig4")) {
    as_shipped("hanger");
    as_shipped("book");
    as_shipped("peg");
  }
  if (experiment_selected(o, "table5")) {
    as_shipped("peg");
    as_shipped("book");
  }
  if (experiment_selected(o, "table6")) as_shipped("book");

  std::vector<LgRun> runs;
  for (const auto& [task, weights] : variants) {
    for (int s = 1; s <= lg_seeds_for(o); ++s) {
      LgRun r;
      r.task = task;
      r.weights = weights;
      r.seed = s;
      r.iterations = o.quick ? 3 : 0;  // 0: the config's own count
      r.dir = o.out_dir + "/runs/" + task + "_" + weights + "_s" + std::to_string(s);
      runs.push_back(r);
    }
  }
  return runs;
}

void execute_lg_runs(const ReproduceOptions& o, const std::string& program, std::vector<LgRun>& runs) {
  std::vector<ChildJob> train_jobs;
  for (const LgRun& r : runs) {
    write_run_config(o, r);
    train_jobs.push_back({{"train", "--config", r.dir + "/config.yaml", "--out", r.dir}, r.dir + "/train.txt"});
  }
  run_jobs(program, train_jobs, o.jobs);
  std::vector<ChildJob> eval_jobs;
  std::vector<size_t> evaluated;
  for (size_t i = 0; i < runs.size(); ++i) {
    if (train_jobs[i].exit_code != 0) {
      runs[i].error = "train exited with " + std::to_string(train_jobs[i].exit_code) + " (see " + runs[i].dir + "/train.txt)";
      continue;
    }
    eval_jobs.push_back({{"eval", "--blob", runs[i].dir + "/controller.blob", "--config", runs[i].dir + "/config.yaml", "--json"},
                         runs[i].dir + "/eval.json"});
    evaluated.push_back(i);
  }
  run_jobs(program, eval_jobs, o.jobs);
  for (size_t j = 0; j < eval_jobs.size(); ++j) {
    LgRun& r = runs[evaluated[j]];
    if (eval_jobs[j].exit_code != 0) {
      r.error = "eval exited with " + std::to_string(eval_jobs[j].exit_code);
      continue;
    }
    const YAML::Node cfg = YAML::LoadFile(r.dir + "/config.yaml");
    const int n = cfg["train"]["samples_per_condition"] ? cfg["train"]["samples_per_condition"].as<int>() : 5;
    read_run_results(r, n);
    r.ok = true;
  }
}

}  // namespace gpsplace::host
