#pragma once
// Guided policy search with a CNN policy by BADMM (paper sections II–III; Levine et al.,
// "End-to-end training of deep visuomotor policies", the paper's ref. [12]). Per iteration:
//   1. sample every condition through the runtime from one blob holding the current TVLG
//      controllers and the current CNN: the paper's ε-greedy scheme (section II.C,
//      badmm_sampling.hpp) or N controller samples; images and joint info are recorded;
//   2. fit the dynamics (eq. 2) and quadratise the task cost (eqs. 7–9) per condition, adapt
//      the KL step as the LG trainer does;
//   then `inner_iterations` times:
//   (a) trajectory step per condition: the KL-constrained LQG step on the BADMM cost
//       (badmm_cost.hpp: task cost + multipliers + KL to the CNN's linearisation);
//   (b) policy step: supervised CNN training on all conditions' samples (and, with
//       sampling.label_runs, on CNN episodes run for that alone), targets the new
//       controllers' means K x + k at the samples' states (shifted by the multipliers,
//       badmm_dual.hpp), weights their precisions Quu (eq. 11, λ = 0.005), by Adam; the policy
//       covariance is the inverse mean precision; with cnn.perturbed_states the set also holds
//       simulator-rendered states around every visited one (perturbed_states.hpp), labelled
//       the same way;
//   (c) dual step per condition: refit the CNN's linearisation on the samples, update the
//       multipliers and the policy weights (badmm_dual.hpp).
// With badmm.trust_region: policy (mirror-descent GPS, cnn_train_config.hpp's TrustRegion)
// the CNN is linearised on each round's samples before (a), step (a) bounds the KL to that
// linearisation instead of to the sampled controller on the plain task cost, and (c) updates
// no multipliers or weights; the rounds before badmm.policy_centre_from_iteration are BADMM's.
// The observation normalisation is fitted on the first iteration's observations (and exported).
// After training the CNN is also quantised to int8, calibrated on the observations of the policy
// step that trained it. With cnn.network_selection: best_training_runs the blobs hold the
// network (and the controllers) of the iteration whose network did best in its noiseless runs
// at the training conditions, not necessarily the last one (best_float_and_int8_runs: in its
// float and its int8 runs together); with weight_average the mean of the last policy steps'
// networks.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cnn/int8_action_error.hpp"
#include "cnn/quantisation_aware_tuning.hpp"
#include "cnn/policy_trainer.hpp"
#include "train/badmm_sampling.hpp"
#include "train/int8_tuning_choice.hpp"
#include "train/cnn_train_config.hpp"

namespace gpsplace::host {

struct CnnConditionIterationStats {
  double mean_cost = 0.0;                  // Σ_t l_t of the kept trajectories, averaged
  double controller_distance_cm = 0.0;     // noiseless controller, final placement error
  double cnn_distance_cm = 0.0;            // noiseless CNN (the one this iteration sampled)
  bool cnn_success = false;
  // cnn.network_selection: best_float_and_int8_runs — the same network quantised to int8 as the
  // export would, noiseless (NaN otherwise, and in the first iteration: its network is untrained).
  double cnn_int8_distance_cm = NAN;
  bool cnn_int8_success = false;
  // With cnn.pose_regression: the sampling network's target estimate on the last control step's
  // image of the noiseless controller / CNN run, RMS error per axis (cm); NaN without the term.
  double controller_last_estimate_cm = NAN, cnn_last_estimate_cm = NAN;
  // The same on every control step's image, t = 0 … T−1 (the image of state x_t), beside the
  // object's reference points' mean offset from their targets in that state (x, y, z in the base
  // frame, cm; Rollout::offset_m): does the estimate hold as the peg comes over the hole? The
  // estimates are empty without the term, the offsets are always there. The run directory
  // writes them to estimates.csv where there are estimates.
  std::vector<double> controller_estimate_cm, cnn_estimate_cm;
  std::vector<std::array<double, 3>> controller_offset_cm, cnn_offset_cm;
  SampleMethod main = SampleMethod::kController;  // ε-greedy main method
  MethodCounts counts;                     // kept trajectories by method
  int label_only = 0;                      // CNN episodes for the policy step only (label_runs)
  double kl = 0.0, eta = 0.0, step_mult = 0.0;
  double mean_policy_weight = 0.0;         // mean_t ν_t after the dual step
  double policy_kl = 0.0;                  // Σ_t KL(p ‖ π̂) after the policy step
  // badmm.trust_region: policy — the trajectory step was centred on π̂ (false: on the sampled
  // controller, in the first iteration or where no η gave a PD backward pass around π̂).
  bool centred_on_policy = false;
  // The trajectory step could be bounded around neither π̂ nor the sampled controller, so the
  // condition kept its sampled controller this round (kl 0; log.csv centre "held").
  bool step_held = false;
};

struct CnnIterationStats {
  int iteration = 0;
  // Trajectories sampled before / after this iteration, all conditions: the kept ones and the
  // label-only CNN episodes (sampling.label_runs) — every episode the trainer learns from.
  int trajectories_before = 0;
  int trajectories_after = 0;
  MethodCounts counts;          // kept trajectories this iteration, all conditions
  int label_only = 0;           // label-only CNN episodes this iteration, all conditions
  double policy_loss_first = 0.0, policy_loss_last = 0.0;  // eq. 11 minibatch losses
  // After the last policy step, on its whole training set (rad, unweighted): RMS of the
  // controllers' mean action minus the network's, and RMS of the controllers' mean action.
  double policy_action_rms = 0.0, policy_target_rms = 0.0;
  int policy_set_size = 0;      // time steps in the policy step's training set
  // Before the policy step, on this round's samples only (states the network has not been
  // trained on, targets of the new controllers): RMS of target minus the network's action
  // (rad, unweighted) — how well the previous policy step generalised to fresh states.
  double policy_fresh_rms = 0.0;
  // cnn.pose_regression (0 when off): images in the pool, the pose head's RMS error on the pool
  // and on the held-out images after the policy step, in cm of target position per labelled
  // axis (the normalised error times the box's half range; equal on the square's two axes).
  int pose_pool_size = 0;
  double pose_pool_cm = 0.0, pose_holdout_cm = 0.0;
  // cnn.selection_targets: the sampling network's noiseless runs at the selection targets, float
  // and (best_float_and_int8_runs) int8: the runs that placed the object and their mean distance
  // (cm); -1 and NaN where not run (the option off, or the first iteration's untrained network).
  int selection_targets_placed = -1, selection_targets_int8_placed = -1;
  double selection_targets_cm = NAN, selection_targets_int8_cm = NAN;
  // best_training_runs / best_float_and_int8_runs: the record the selection compared for the
  // sampling network, over all its runs above (placements, mean distance in cm); -1 and NaN in
  // the first iteration or without a best_* selection.
  int selection_record_placed = -1;
  double selection_record_cm = NAN;
  double seconds_sampling = 0.0, seconds_dynamics = 0.0, seconds_traj_opt = 0.0, seconds_policy = 0.0;
  double wall_seconds = 0.0;
  std::vector<CnnConditionIterationStats> conditions;
};

struct CnnTrainResult {
  // TVLG controllers + float32 CNN of the last good iteration (of the selected one,
  // cnn.network_selection: best_training_runs, when training ended without an error).
  std::vector<uint8_t> blob;
  std::vector<uint8_t> blob_int8;  // same with the int8 CNN (empty if quantisation failed)
  std::string int8_error;
  // The int8 network's action against the float one on the last policy step's observations
  // (samples 0 when there is no int8 blob).
  cnn::Int8ActionError int8_action_error;
  // With cnn.calibration_joint_coverage < 1, calibration_fc2_scales: per_channel or
  // int8_head_bits: 16: the same for the default quantisation (min and max, one FC2 scale, an
  // 8-bit head), the comparison the options are judged by; samples 0 otherwise.
  cnn::Int8ActionError int8_action_error_minmax;
  // cnn.int8_tuning: the quantisation-aware tuning of the int8 blob's network (steps 0 when off).
  cnn::QuantisationAwareTuningReport int8_tuning;
  double int8_tuning_seconds = 0.0;
  // cnn.int8_tuning.selection: training_runs — every checked set of weights, untuned first, as
  // its int8 blob ran (int8_tuning_choice.hpp); int8_tuning.best_step names the one exported.
  // Empty otherwise.
  std::vector<Int8TuningCandidate> int8_tuning_candidates;
  std::vector<CnnIterationStats> history;
  MethodCounts counts;             // every kept trajectory of the run (Table IV)
  int label_only = 0;              // label-only CNN episodes of the run (sampling.label_runs)
  std::vector<double> final_cnn_distance_cm;  // the final float CNN, noiseless, per condition
  int final_cnn_successes = 0;                // of those runs, the ones that placed the object
  // cnn.network_selection: best_float_and_int8_runs — the same for its int8 quantisation (empty
  // and 0 otherwise); selected_cnn_int8_* below are the deployed network's.
  std::vector<double> final_cnn_int8_distance_cm;
  int final_cnn_int8_successes = 0;
  // The network the blobs hold (cnn.network_selection): the iteration whose policy step trained
  // it (-1: none, the untrained network of a run that stopped in its first iteration), and its
  // noiseless runs at the training conditions — the final ones for the last network, the next
  // iteration's sampling round's otherwise. The blobs' controllers are that iteration's too.
  int selected_iteration = -1;
  std::vector<double> selected_cnn_distance_cm;
  int selected_cnn_successes = 0;
  std::vector<double> selected_cnn_int8_distance_cm;
  int selected_cnn_int8_successes = 0;
  // cnn.selection_targets: the targets (base frame, m) and the deployed network's noiseless runs
  // there, float and (best_float_and_int8_runs) int8, per target (empty where not run).
  std::vector<std::array<double, 3>> selection_targets;
  // The final network's record as the selection compared it (-1 and NaN without a best_* selection).
  int final_selection_record_placed = -1;
  double final_selection_record_cm = NAN;
  std::vector<double> selected_target_distance_cm, selected_target_int8_distance_cm;
  int selected_target_successes = 0, selected_target_int8_successes = 0;
  // NetworkSelection::kWeightAverage: how many policy steps' networks the deployed mean is of
  // (0 otherwise); selected_iteration is then the last iteration, whose controllers it carries.
  int averaged_networks = 0;
  bool stopped_early = false;
  std::string error;               // non-empty if an iteration was aborted (NaN loss, solver)
};

// What the policy step trained on, for dumps and offline studies: per sample of `set`, its
// condition, its sample index within its round, its time step and its round (0 = this
// iteration's samples, r = r rounds earlier, with cnn.replay_iterations > 1) and whether it is
// a visited state (0) or one the simulator made from it (1: cnn.perturbed_states,
// cnn.shifted_states, cnn.cross_condition_states). A round's
// label-only CNN episodes (sampling.label_runs) have the sample indices after its kept ones.
struct PolicyStepRecord {
  int iteration = 0;
  const cnn::PolicyTrainingSet* set = nullptr;  // valid during the callback only
  std::vector<int> condition, sample, time_step, round, perturbed;
  std::vector<size_t> image_shape;              // H, W, C of set->images
};

struct CnnTrainCallbacks {
  std::function<void(const CnnIterationStats&, const std::vector<uint8_t>& blob)> on_iteration;
  // After the policy step's set is built and before the network trains on it.
  std::function<void(const PolicyStepRecord&)> on_policy_step;
  std::function<bool()> should_stop;
  // When set, after every good iteration: that iteration's network with its controllers as the
  // float blob (on_iteration's) and quantised to int8 as the export would quantise it, calibrated
  // on the policy step's set that trained it (empty where it cannot be quantised). A
  // quantisation more per iteration; for studying every network of a run offline, which model
  // selection (cnn.network_selection) would deploy.
  std::function<void(int iteration, const std::vector<uint8_t>& float_blob, const std::vector<uint8_t>& int8_blob)>
      on_network;
};

// Throws ConfigError / sim errors for a bad config; a failing iteration stops training with
// `error` set and the last good blob kept.
CnnTrainResult train_cnn_badmm(const CnnTrainConfig& config, const CnnTrainCallbacks& callbacks);

}  // namespace gpsplace::host
