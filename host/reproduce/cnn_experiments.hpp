#pragma once
// The paper's CNN experiments as `gpsplace train` runs of the CNN configs (BADMM guided policy
// search) followed by `gpsplace eval --policy cnn`: Table III (original vs ε-greedy sampling),
// Table IV (trajectories by method), Fig. 3 (with and without FC1, section IV.A.3 variant),
// Fig. 9 (CNN learning curve) and Table VII (4 training vertices, 5 interior test points, float
// and int8).
#include <string>
#include <vector>

#include "reproduce/lg_experiments.hpp"

namespace gpsplace::host {

struct CnnRun {
  std::string config;    // file name in the config folder, e.g. peg_cnn_fast.yaml
  std::string sampling;  // epsilon_greedy | controller
  int seed = 1;
  int iterations = 0;    // 0: the config's own count
  std::string dir;
  bool with_generalisation = false;  // Table VII evaluation (train vertices + test points)
  // Filled after the run:
  bool ok = false;
  std::string error;
  std::vector<double> final_cnn_error_cm;        // per training condition, float CNN, noise-free
  std::vector<std::vector<double>> curve_cm;     // [iteration][condition] CNN distance
  std::vector<int> samples;                      // per iteration: samples per condition so far
  int controller_trajectories = 0, cnn_trajectories = 0;
  std::vector<int> train_successes_float, test_successes_float;  // out of runs per position
  std::vector<int> train_successes_int8, test_successes_int8;
  std::vector<double> train_error_cm_float, train_error_cm_int8;  // per position, cm (first run)
  std::vector<double> test_error_cm_float, test_error_cm_int8;
  double wall_seconds = 0.0, seconds_per_iteration = 0.0;
};

// The CNN runs the selected experiments need.
std::vector<CnnRun> plan_cnn_runs(const ReproduceOptions& o);

// Trains and evaluates them; the Table VII test points (5, seeded) go to DIR/table7_targets.txt.
void execute_cnn_runs(const ReproduceOptions& o, const std::string& program, std::vector<CnnRun>& runs);

// The 5 Table VII test points (drawn once, seed 7) for the config's square.
std::vector<std::vector<double>> table7_test_points(const ReproduceOptions& o, const std::string& config);

}  // namespace gpsplace::host
