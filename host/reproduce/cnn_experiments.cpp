#include "reproduce/cnn_experiments.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "train/cnn_evaluate.hpp"

namespace gpsplace::host {

namespace {

constexpr int kTable7Runs = 5;          // runs per position (paper)
constexpr int kTable7TestPoints = 5;
constexpr uint64_t kTable7PointSeed = 7;

int cnn_seeds_for(const ReproduceOptions& o) { return o.quick ? 1 : 3; }
constexpr int kQuickCnnTrainSteps = 25;  // Adam steps per policy step in --quick (configs: 200)

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, sep);) out.push_back(cell);
  return out;
}

void write_run_config(const ReproduceOptions& o, const CnnRun& run) {
  YAML::Node doc = YAML::LoadFile(o.config_dir + "/" + run.config);
  doc["sampling"]["scheme"] = run.sampling;
  doc["train"]["seed"] = run.seed;
  doc["train"]["threads"] = 1;
  if (run.iterations > 0) doc["train"]["iterations"] = run.iterations;
  // The quick protocol checks that every table and figure is produced, not what the network
  // learns: a few Adam steps per policy step exercise the same code at a fraction of the cost.
  if (o.quick) doc["cnn"]["train_steps"] = kQuickCnnTrainSteps;
  std::filesystem::create_directories(run.dir);
  std::ofstream(run.dir + "/config.yaml") << doc << "\n";
}

// Successes per position from an eval report with `runs` runs per target, in target order.
std::vector<int> successes_per_target(const nlohmann::json& report, int runs, std::vector<double>* errors) {
  std::vector<int> out;
  int i = 0;
  for (const auto& r : report["runs"]) {
    if (i % runs == 0) out.push_back(0);
    if (r["success"].get<bool>()) ++out.back();
    if (errors != nullptr && i % runs == 0) errors->push_back(r["placement_error_cm"].get<double>());
    ++i;
  }
  return out;
}

void read_training(CnnRun& run) {
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(run.dir + "/summary.json"));
  run.controller_trajectories = summary["trajectories"]["controller"].get<int>();
  run.cnn_trajectories = summary["trajectories"]["cnn"].get<int>();
  run.wall_seconds = summary["wall_seconds"].get<double>();
  run.seconds_per_iteration = summary["wall_seconds_per_iteration"].get<double>();
  for (const auto& d : summary["final_cnn_distance_cm"]) run.final_cnn_error_cm.push_back(d.get<double>());
  const YAML::Node cfg = YAML::LoadFile(run.dir + "/config.yaml");
  const int n = cfg["train"]["samples_per_condition"] ? cfg["train"]["samples_per_condition"].as<int>() : 5;
  std::ifstream log(run.dir + "/log.csv");
  std::string line;
  std::getline(log, line);
  const std::vector<std::string> header = split(line, ',');
  std::vector<size_t> columns;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i].rfind("cnn_dist_cm_", 0) == 0) columns.push_back(i);
  }
  int iteration = 0;
  while (std::getline(log, line)) {
    const std::vector<std::string> cells = split(line, ',');
    std::vector<double> row;
    for (size_t c : columns) row.push_back(std::stod(cells.at(c)));
    run.curve_cm.push_back(row);
    run.samples.push_back(n * iteration);
    ++iteration;
  }
  run.curve_cm.push_back(run.final_cnn_error_cm);
  run.samples.push_back(n * iteration);
}

}  // namespace

std::vector<std::vector<double>> table7_test_points(const ReproduceOptions& o, const std::string& config) {
  const YAML::Node doc = YAML::LoadFile(o.config_dir + "/" + config);
  const auto c = doc["task"]["square_center"].as<std::vector<double>>();
  const double side = doc["task"]["square_side"].as<double>();
  std::vector<std::vector<double>> out;
  for (const auto& p : random_square_points(Eigen::Vector3d(c[0], c[1], c[2]), side, kTable7TestPoints, kTable7PointSeed)) {
    out.push_back({p[0], p[1], p[2]});
  }
  return out;
}

std::vector<CnnRun> plan_cnn_runs(const ReproduceOptions& o) {
  std::vector<CnnRun> runs;
  auto add = [&](const std::string& config, const std::string& sampling, bool generalisation) {
    for (int s = 1; s <= cnn_seeds_for(o); ++s) {
      for (const CnnRun& r : runs) {
        if (r.config == config && r.sampling == sampling && r.seed == s) return;
      }
      CnnRun r;
      r.config = config;
      r.sampling = sampling;
      r.seed = s;
      r.iterations = o.quick ? 2 : 0;
      r.with_generalisation = generalisation && s == 1;
      r.dir = o.out_dir + "/runs/" + std::filesystem::path(config).stem().string() + "_" + sampling + "_s" +
              std::to_string(s);
      runs.push_back(r);
    }
  };
  const bool table7 = experiment_selected(o, "table7");
  if (experiment_selected(o, "table3") || experiment_selected(o, "table4") || experiment_selected(o, "fig9") || table7) {
    add("peg_cnn_fast.yaml", "epsilon_greedy", table7);
  }
  if (experiment_selected(o, "table3")) add("peg_cnn_fast.yaml", "controller", false);
  if (experiment_selected(o, "fig3")) {
    add("peg_cnn_iva3.yaml", "epsilon_greedy", false);
    add("peg_cnn_nofc1.yaml", "epsilon_greedy", false);
  }
  return runs;
}

void execute_cnn_runs(const ReproduceOptions& o, const std::string& program, std::vector<CnnRun>& runs) {
  std::vector<ChildJob> train_jobs;
  for (const CnnRun& r : runs) {
    write_run_config(o, r);
    train_jobs.push_back({{"train", "--config", r.dir + "/config.yaml", "--out", r.dir}, r.dir + "/train.txt"});
  }
  run_jobs(program, train_jobs, o.jobs);

  const std::string targets_file = o.out_dir + "/table7_targets.txt";
  {
    std::ofstream t(targets_file);
    t << "# Table VII test points: 5 uniform draws (seed " << kTable7PointSeed << ") inside the 20 cm square\n";
    for (const auto& p : table7_test_points(o, "peg_cnn_fast.yaml")) t << p[0] << ", " << p[1] << ", " << p[2] << "\n";
  }
  struct EvalSlot {
    size_t run;
    std::string what;  // train_float, train_int8, test_float, test_int8
  };
  std::vector<ChildJob> eval_jobs;
  std::vector<EvalSlot> slots;
  for (size_t i = 0; i < runs.size(); ++i) {
    CnnRun& r = runs[i];
    if (train_jobs[i].exit_code != 0) {
      r.error = "train exited with " + std::to_string(train_jobs[i].exit_code) + " (see " + r.dir + "/train.txt)";
      continue;
    }
    read_training(r);
    r.ok = true;
    if (!r.with_generalisation) continue;
    for (const char* quant : {"float", "int8"}) {
      const std::string blob = r.dir + (std::string(quant) == "int8" ? "/policy_int8.blob" : "/policy.blob");
      const std::vector<std::string> base{"eval", "--blob", blob, "--config", r.dir + "/config.yaml", "--policy", "cnn",
                                          "--quant", quant, "--runs", std::to_string(kTable7Runs), "--json"};
      std::vector<std::string> train_args = base;
      eval_jobs.push_back({train_args, r.dir + "/eval_train_" + quant + ".json"});
      slots.push_back({i, std::string("train_") + quant});
      std::vector<std::string> test_args = base;
      test_args.insert(test_args.end(), {"--targets", targets_file});
      eval_jobs.push_back({test_args, r.dir + "/eval_test_" + quant + ".json"});
      slots.push_back({i, std::string("test_") + quant});
    }
  }
  run_jobs(program, eval_jobs, o.jobs);
  for (size_t j = 0; j < eval_jobs.size(); ++j) {
    CnnRun& r = runs[slots[j].run];
    if (eval_jobs[j].exit_code != 0) {
      r.ok = false;
      r.error = "eval (" + slots[j].what + ") exited with " + std::to_string(eval_jobs[j].exit_code) + " (see " +
                eval_jobs[j].stdout_path + ")";
      continue;
    }
    const nlohmann::json report = nlohmann::json::parse(std::ifstream(eval_jobs[j].stdout_path));
    const std::string& w = slots[j].what;
    if (w == "train_float") r.train_successes_float = successes_per_target(report, kTable7Runs, &r.train_error_cm_float);
    if (w == "train_int8") r.train_successes_int8 = successes_per_target(report, kTable7Runs, &r.train_error_cm_int8);
    if (w == "test_float") r.test_successes_float = successes_per_target(report, kTable7Runs, &r.test_error_cm_float);
    if (w == "test_int8") r.test_successes_int8 = successes_per_target(report, kTable7Runs, &r.test_error_cm_int8);
  }
}

}  // namespace gpsplace::host
