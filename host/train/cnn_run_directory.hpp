#pragma once
// The output directory of `gpsplace train` for a `policy: cnn` config:
//   policy.blob       TVLG controllers + float32 CNN, rewritten atomically after every good
//                     iteration (a crash or SIGINT never leaves a partial blob);
//   policy_int8.blob  the same with the post-training-quantised int8 CNN (at the end);
//   log.csv           one row per iteration: trajectories so far, kept trajectories by method
//                     (Table IV), eq. 11 losses, the sampling network's runs at the
//                     cnn.selection_targets (placed, mean cm; float, int8; -1 and NaN when
//                     not run), per condition the ε-greedy main method, the noiseless controller's and CNN's final distances (cm: the learning curve
//                     of Figs. 3 and 9 against `trajectories_before`), KL, η, step, policy
//                     weight, KL to the policy, the trust region's centre (policy or
//                     controller, badmm.trust_region), the noiseless int8 CNN's final distance
//                     (cm; cnn.network_selection: best_float_and_int8_runs, NaN otherwise) and
//                     the seconds of each stage;
//   estimates.csv     with cnn.pose_regression, one row per iteration, condition, noiseless run
//                     (controller or cnn) and control step t: the sampling network's target
//                     estimate on that step's image (RMS per axis, cm) and the object's mean
//                     offset from its targets in state x_t (cm, base frame);
//   networks/         with `gpsplace train --keep-networks`: iteration_<ii>.blob and
//                     iteration_<ii>_int8.blob, every iteration's network (CnnTrainCallbacks::
//                     on_network), for evaluating each of them (tests/badmm/experiments/
//                     run_table7.sh takes a blob pair), and with cnn.int8_tuning.selection:
//                     training_runs int8_tuning_step_<nnnn>.blob, every int8 blob the
//                     selection ran (the exported one is policy_int8.blob);
//   summary.json      at the end: Table IV counts and ratio, the final CNN's distances, timing.
#include <fstream>
#include <string>
#include <vector>

#include "train/badmm_trainer.hpp"

namespace gpsplace::host {

class CnnRunDirectory {
 public:
  CnnRunDirectory(std::string dir, int conditions);
  void record_iteration(const CnnIterationStats& stats, const std::vector<uint8_t>& blob);
  // networks/iteration_<ii>.blob and, when not empty, networks/iteration_<ii>_int8.blob.
  void record_network(int iteration, const std::vector<uint8_t>& float_blob, const std::vector<uint8_t>& int8_blob);
  // networks/int8_tuning_step_<nnnn>.blob: one checked set of the int8 tuning's weights as it
  // ran (cnn.int8_tuning.selection: training_runs).
  void record_int8_tuning_candidate(size_t step, const std::vector<uint8_t>& int8_blob);
  // Writes policy_int8.blob (if any) and summary.json.
  void finish(const CnnTrainConfig& config, const CnnTrainResult& result, double wall_seconds);
  const std::string& blob_path() const { return blob_path_; }
  std::string int8_blob_path() const { return dir_ + "/policy_int8.blob"; }

 private:
  void record_estimates(const CnnIterationStats& stats);  // estimates.csv, when the stats have them
  std::string networks_dir() const;                       // dir/networks, created if absent

  std::string dir_;
  std::string blob_path_;
  std::ofstream log_;
  std::ofstream estimates_;  // opened at the first iteration that has estimates
};

}  // namespace gpsplace::host
