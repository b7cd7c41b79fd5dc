#include "train/cnn_evaluate.hpp"

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "sim/plant.hpp"
#include "train/cnn_rollout.hpp"

namespace gpsplace::host {

const char* cnn_format_name(const BlobView& blob) {
  return cnn_is_int8(blob.cnn.format) ? "int8" : "float";  // either int8 format
}

EvalReport evaluate_cnn(const BlobView& blob, const sim::PlantConfig& plant_config,
                        const sim::TaskConfig& task_config, const CnnEvalOptions& options) {
  if (!blob.has_cnn) throw std::runtime_error("the blob has no CNN policy section (train with policy: cnn)");
  if (!options.quant.empty() && options.quant != cnn_format_name(blob)) {
    throw std::runtime_error(std::string("--quant ") + options.quant + ": the blob's CNN is " + cnn_format_name(blob) +
                             " (the int8 model is policy_int8.blob of the run directory)");
  }
  sim::Plant plant(plant_config, task_config);
  check_camera_matches_cnn(blob, plant);
  const CnnPolicyRuntime runtime(blob);

  std::vector<EpisodeStart> starts;
  if (!options.targets.empty()) {
    for (const Eigen::Vector3d& target : options.targets) {
      EpisodeStart s;
      s.condition = -1;
      s.has_target = true;
      s.target = target;
      starts.push_back(s);
    }
  } else {
    std::vector<int> conditions = options.conditions;
    if (conditions.empty())
      for (int m = 0; m < plant.num_conditions(); ++m) conditions.push_back(m);
    for (int m : conditions) {
      check_blob_condition_target(blob, plant, m);
      EpisodeStart s;
      s.condition = m;
      starts.push_back(s);
    }
  }

  EvalReport report;
  report.task = sim::task_name(task_config.kind);
  report.policy = "cnn";
  for (size_t i = 0; i < starts.size(); ++i) {
    for (int r = 0; r < options.runs; ++r) {
      const Rollout ro = run_cnn_episode(plant, blob, runtime, starts[i], {},
                                         episode_seed(options.seed, 0, static_cast<int>(i), r), nullptr);
      report.runs.push_back(eval_run_of(
          starts[i].condition, starts[i].has_target ? starts[i].target : plant.condition(starts[i].condition).target,
          ro));
    }
  }
  finish_eval_report(&report);
  return report;
}

std::vector<Eigen::Vector3d> read_targets_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open the targets file " + path);
  std::vector<Eigen::Vector3d> out;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream fields(line);
    double v[3];
    int got = 0;
    while (got < 3 && fields >> v[got]) ++got;
    std::string rest;
    if (got == 0 && !(fields.clear(), fields >> rest)) continue;  // blank
    if (got != 3 || (fields >> rest) || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": expected three numbers x, y, z (m)");
    }
    out.emplace_back(v[0], v[1], v[2]);
  }
  if (out.empty()) throw std::runtime_error(path + ": no targets");
  return out;
}

std::vector<Eigen::Vector3d> random_square_points(const Eigen::Vector3d& center, double side, int count,
                                                  uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5 * side, 0.5 * side);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < count; ++i) {
    const double dx = u(rng), dy = u(rng);
    out.emplace_back(center.x() + dx, center.y() + dy, center.z());
  }
  return out;
}

}  // namespace gpsplace::host
