#pragma once
// The configuration of CNN-policy training (`policy: cnn`): the training config of
// train_config.hpp plus three sections, every key optional with the default below (the public
// GPS algorithm_badmm defaults where the paper is silent):
//
// cnn:       architecture (table_i | section_iv_a3), then overrides conv1_channels,
//            conv2_channels, pool_after_conv2, fc1_outputs (0 = no FC1, Fig. 3), fc2_outputs,
//            image_features (flatten | soft_argmax, cnn_section.hpp) and softmax_gain (the
//            soft-argmax's initial β), linear_skip (true: FC3's output plus a linear map of
//            FC2's input, folded into FC2 and FC3 for the blob, linear_skip_fold.hpp; false =
//            Table I), robot_input (joints | state | target_relative, CnnRobotInput),
//            unread_robot_inputs (none | joint_angles | joints | joints_and_point_velocities,
//            UnreadRobotInputs),
//            image_to_fc2 (false: with target_relative only, the image reaches the action
//            only through the target's estimate; true = Table I); the input size is the
//            camera's (plant.camera.width/height). Training (eq. 11):
//            learning_rate (Adam), final_learning_rate (Adam's step size at a policy step's
//            last step, cosine from learning_rate; absent = constant), weight_decay (λ = 0.005),
//            batch_size, train_steps (Adam steps per policy step), head_train_steps and
//            head_batch_size (Adam steps on FC2/FC3 alone after them, image path frozen;
//            0 = off, the paper), seed, image_normalisation (global | per_channel),
//            calibration_samples (observations for the int8 post-training quantisation),
//            calibration_joint_coverage (the share of their normalised joint values the int8
//            concat range holds, (0, 1], 1 = min/max; the rest saturate),
//            calibration_fc2_scales (per_tensor | per_channel: FC2's output at one int8 scale
//            per unit, folded into FC3; cnn_quantise.hpp), int8_head_bits (8 | 16: the int8
//            blob's concat and FC2 output in int16, kCnnFormatInt8Head16; 8 = the int8),
//            int8_tuning {steps, learning_rate, batch_size, check_every, selection}
//            (quantisation-aware tuning of the int8 blob's network,
//            quantisation_aware_tuning.hpp; steps 0 = off; selection smallest_gap |
//            training_runs: which checked weights the int8 blob gets),
//            replay_iterations (how many sampling rounds' states the policy step trains on),
//            precision_weighting (controller | task_curvature | unit_trace | isotropic),
//            refit_joint_normalisation (true | false), perturbed_states {per_step,
//            joint_sigma, velocity_sigma} (perturbed_states.hpp; per_step 0 = off, the paper),
//            cross_condition_states (per visited state, 0 = off, the paper; see below),
//            shifted_states {per_episode, margin} (shifted_states.hpp; 0 = off, the paper),
//            late_step_weight (>= 1, 1 = off, the paper; see below),
//            phase_input (true | false; see below),
//            network_selection (last_iteration | best_training_runs | best_float_and_int8_runs |
//            weight_average,
//            NetworkSelection), weight_average_networks (K >= 2 with weight_average only),
//            selection_targets (N >= 0 with best_training_runs | best_float_and_int8_runs only),
//            selection_rank (pooled | vertices_first, with selection_targets > 0 only),
//            pose_regression {images_per_iteration, weight, margin, pool, holdout, object_offset,
//            arm_follows_target}
//            (PoseRegressionSettings; images_per_iteration 0 = off, the paper).
// badmm:     trust_region (controller | policy, TrustRegion), policy_centre_max_gap_cm,
//            policy_centre_from_iteration,
//            inner_iterations,
//            policy_dual_rate, policy_dual_rate_gain, lg_step,
//            initial_weight, max_weight (badmm_dual.hpp), linearisation {method (regression |
//            network_jacobian, PolicyLinearisationMethod), prior_mean_strength,
//            prior_pseudo_counts, regularization} (badmm_policy_linearisation.hpp).
// sampling:  scheme (epsilon_greedy | controller), epsilon (section II.C), label_runs (CNN
//            episodes a condition and iteration that only the policy step learns from).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cnn/cnn_architecture.hpp"
#include "cnn/observation_normalisation.hpp"
#include "train/badmm_dual.hpp"
#include "train/badmm_policy_linearisation.hpp"
#include "train/badmm_sampling.hpp"
#include "train/perturbed_states.hpp"
#include "train/shifted_states.hpp"
#include "train/train_config.hpp"

namespace gpsplace::host {

// How the policy step weights each time step's action error (eq. 11's Quu).
enum class PrecisionWeighting {
  kController,     // Quu of the controller as optimised: the task cost scaled by 1/(η + ν_t)
  kTaskCurvature,  // (η + ν_t)·Quu: the task cost's curvature, comparable across conditions and
                   // iterations (η spans 0.005–400 between conditions of one run)
  kUnitTrace,      // dU·Quu/tr(Quu): every time step counts the same, Quu keeps the directions
  kIsotropic,      // s·I with s = the set's mean tr(Quu)/dU: every time step and every joint
                   // counts the same (a plain squared action error at eq. 11's scale, so λ
                   // keeps its meaning); the controllers' Quu still sets the policy covariance
};

// cnn.pose_regression: a target-position term in every policy step (cnn::PolicyTrainerConfig,
// target_position_images.hpp). Each iteration renders `images_per_iteration` images with the
// fixture anywhere in the training targets' box widened by `margin` (m) and the arm at states
// the iteration's samples visited; the policy step trains on the newest `pool` of them with
// weight `weight` on the term. `holdout` images rendered once before training (their own
// targets and the start pose) measure how well the image path places targets it never trained
// on (log.csv pose_holdout_cm). Beyond the paper; off by default.
struct PoseRegressionSettings {
  int images_per_iteration = 0;
  double weight = 1.0;
  double margin = 0.02;  // m
  int pool = 2000;
  int holdout = 100;
  // true: the labels also hold the held object's offset from its targets
  // (target_position_images.hpp), so that the features place the object against the hole too.
  bool object_offset = false;
  // The part of the images (0 … 1) with the arm carried along with the target: a visited pose
  // moved by inverse kinematics so that the object stands against the drawn target as it stood
  // against its run's (ArmFollowing, target_position_images.hpp). The estimate then also learns
  // the views with the peg over the hole. 0: the arm at the visited pose as it was.
  double arm_follows_target = 0.0;
};

// What the network reads of the robot besides the image: the first J entries of the state x
// (blob.hpp; the trainer sets architecture.joint_dim from it and the arm).
enum class CnnRobotInput {
  kJoints,  // [q; qd], J = 2n (Table I)
  // all of x, J = dX: also the end-effector points and their velocities in the base frame, as
  // the controllers and Levine et al.'s visuomotor policies see the arm. The action can then
  // follow the controllers' u = K x + k without the network learning forward kinematics.
  kState,
  // all of x, J = dX, with the end-effector points taken against where the image says they
  // should go: the network estimates the target from its image features (trained by the
  // cnn.pose_regression term, which this needs) and reads (x_k − x*_k(p̂))/s_k for the points
  // (architecture.target_outputs, target_estimate_fold.hpp). The controllers' feedback acts on
  // that offset; at a target between the training ones it is the same function of what is seen.
  kTargetRelative,
};
const char* robot_input_name(CnnRobotInput input);  // the config's word: joints, state, target_relative

// Robot inputs the network is given but FC2 does not read (CnnPolicyNet::set_unread_robot_inputs;
// beyond Table I). The arm's configuration tells the network which training target it is heading
// for from the first steps on (held-out error with blank images 0.0238 rad against 0.0224 with
// them), so it can fit each target's controller without reading where the target is; without
// q it has to act on the peg's offset from the estimated target and its velocities. Without
// any velocity it cannot copy the motion it is in: behaviour cloned from smooth trajectories
// can learn u_t ≈ c·(velocity), where the velocity predicts the next action, and that action
// then dies out with the motion. (Measured without qd: the network's command still dies out
// where it stalls, so that is not why; tests/badmm/experiments/README.md, "Where the peg goes".)
enum class UnreadRobotInputs {
  kNone,                      // Table I
  kJointAngles,               // q
  kJoints,                    // q and qd
  kJointsAndPointVelocities,  // q, qd and the points' velocities: FC2 reads the points alone
};
// none, joint_angles, joints, joints_and_point_velocities
const char* unread_robot_inputs_name(UnreadRobotInputs unread);
// unread[j] for the J robot inputs of an arm of n joints, the leading entries of x = [q; qd;
// points (3P); point velocities (3P)] (blob.hpp); empty when the mode needs the points and J
// is not the full state 2n + 6P with P ≥ 1.
std::vector<bool> unread_robot_input_mask(UnreadRobotInputs unread, int n, int J);

// Which of the run's networks its blobs hold.
enum class NetworkSelection {
  kLastIteration,  // the last policy step's (the paper)
  // The one whose noiseless runs at the training conditions placed the most objects, then
  // ended nearest their targets on average (cm). Every iteration samples the network of the
  // previous policy step once without noise at every condition (section II.C), and the run
  // ends with the same runs of the final network, so the choice costs no episode; those runs
  // are deterministic, and `gpsplace eval` at the conditions repeats them. Why: from one
  // iteration to the next the network's noiseless runs swing by centimetres at a vertex
  // (tests/badmm/experiments/README.md), and the last network is often not the best one the
  // run had. Model selection on the training conditions, beyond the paper.
  kBestTrainingRuns,
  // kBestTrainingRuns counting the int8 network's noiseless runs at the training conditions
  // beside the float network's: each candidate is quantised as the export quantises the
  // deployed one (calibrated on the policy step's set that trained it, the int8_head_bits and
  // calibration options) and run once per condition, M more episodes an iteration that nothing
  // trains on. Why: a float network that places every peg can lose one or two in int8 (the
  // int8 action moves by 7-11 % of the float RMS), and the selection on float runs alone does
  // not see it. More placements over both, then nearer over both.
  kBestFloatAndInt8Runs,
  // The element-wise mean of the weights of the last weight_average_networks policy steps'
  // networks (cnn/cnn_weight_average.hpp: stochastic weight averaging along the run). Each
  // policy step fine-tunes the last network on a new round's samples only, and its noiseless
  // runs swing from one step to the next; the mean is fitted to no single round. Beyond the
  // paper; needs the normalisation fixed after the first policy step (refit_joint_normalisation
  // false). The blobs hold the last iteration's controllers.
  kWeightAverage,
};
// last_iteration, best_training_runs, best_float_and_int8_runs, weight_average
const char* network_selection_name(NetworkSelection selection);

struct CnnTrainingSettings {
  cnn::CnnArchitecture architecture;  // image size set from the camera, joint_dim by the trainer
  CnnRobotInput robot_input = CnnRobotInput::kJoints;
  UnreadRobotInputs unread_robot_inputs = UnreadRobotInputs::kNone;
  // Soft-argmax features: the softmax gain β the network starts from (it is learnt). At β = 1
  // a softmax over a 32 × 32 map of ReLU outputs of order 1 is nearly uniform.
  double softmax_gain = 1.0;
  double learning_rate = 1e-3;
  // Adam's step size at a policy step's last Adam step, a half cosine from learning_rate
  // (cnn::adam_step_size); < 0 (the key absent) = learning_rate throughout.
  double final_learning_rate = -1.0;
  double weight_decay = 0.005;        // λ, eq. 11
  int batch_size = 25;
  int train_steps = 200;              // Adam steps per BADMM policy step
  // After them, Adam steps on the layers after the concat alone with the image path frozen
  // (cnn::PolicyTrainerConfig::head_iterations; 0 = off, the paper), on minibatches of
  // head_batch_size (0 = batch_size).
  int head_train_steps = 0;
  int head_batch_size = 0;
  uint64_t seed = 1;
  cnn::ImageNormalisation image_normalisation = cnn::ImageNormalisation::kPerChannel;
  int calibration_samples = 200;      // observations for int8 calibration
  // The fraction of the calibration observations' normalised joint values the int8 concat
  // range holds (cnn::QuantisationOptions::joint_range_coverage); 1 = min/max.
  double calibration_joint_coverage = 1.0;
  // cnn.calibration_fc2_scales: per_channel = cnn::QuantisationOptions::fc2_channel_scales;
  // per_tensor (the default) = one scale for FC2's output.
  bool calibration_fc2_channel_scales = false;
  // cnn.int8_head_bits: cnn::QuantisationOptions::head_bits (8, the default: all int8; 16: the
  // concat and FC2's output int16).
  int int8_head_bits = 8;
  // cnn.int8_tuning {steps, learning_rate, batch_size, check_every}: quantisation-aware tuning of
  // the network the int8 blob gets, on the policy step's set that trained it, before it is
  // quantised (cnn::tune_for_quantisation; steps 0 = off, post-training quantisation alone). The
  // float blob keeps the untuned network; the int8 action error is measured against it. With
  // network_selection: best_float_and_int8_runs every candidate is tuned as it would be exported.
  int int8_tuning_steps = 0;
  double int8_tuning_learning_rate = 1e-5;
  int int8_tuning_batch_size = 64;
  int int8_tuning_check_every = 50;
  // cnn.int8_tuning.selection: smallest_gap (the default) exports the checked weights of the
  // smallest rounded-action gap over the set; training_runs quantises every checked set (the
  // untuned one included) on the tuning's grids, runs its int8 blob without noise at the
  // training conditions (and at cnn.selection_targets where set) and exports the one that
  // placed the most objects, a tie to the smaller gap. Why: the gap is an average over 4 480
  // states, and at a vertex the peg goes in or rests on the rim by millimetres that the average
  // does not show (tests/badmm/experiments/README.md, "Quantisation-aware tuning").
  bool int8_tuning_by_training_runs = false;
  // The policy step trains on the kept samples of the last `replay_iterations` sampling rounds
  // of each condition (1 = this round only, the public GPS code). Older states are relabelled
  // with the current controller's mean action and precision at that time step, so every target
  // is what the controller now does there; more rounds give the network the neighbourhood of
  // the trajectories it will visit, not just 4 samples a condition.
  int replay_iterations = 1;
  PrecisionWeighting precision_weighting = PrecisionWeighting::kController;
  // Re-fit the joint inputs' normalisation on every policy step's training set (the network's
  // function is kept: CnnPolicyNet::rescale_joint_normalisation). false = fitted once, on the
  // first iteration's observations, as the images always are.
  bool refit_joint_normalisation = false;
  // Simulator-rendered states around every kept sample's visited states, labelled by the
  // controllers in the policy step (perturbed_states.hpp). Off by default: the paper's robot
  // has only the states it visited.
  PerturbedStateConfig perturbed_states;
  // Cross-condition states: every visited state of this round's kept samples of condition a is
  // also rendered with the fixture of `cross_condition_states` other conditions b (distinct,
  // drawn per state; all others when >= M - 1) and labelled with b's controller at that step,
  // u = K_b,t x_a + k_b,t (clamped as every target is). The robot input then no longer tells
  // which target the action is for, only the image does: without them the policy step can fit
  // its targets from the joints alone (held-out error with blank images 0.0238 rad against
  // 0.0224 with them). 0 = off: the paper labels each state by its own condition only.
  int cross_condition_states = 0;
  // Every kept and label-only episode also carried rigidly to `per_episode` targets drawn over
  // the training targets' box (widened by `margin`), its states labelled by the vertex
  // controller's action mapped through the object's point Jacobians (shifted_states.hpp). Needs
  // targets that differ (the CNN square). Off by default: the paper's network learns actions at
  // the training targets only.
  ShiftedStateConfig shifted_states;
  // The network also reads the control step's phase t / (T - 1) as its last robot input
  // (cnn_section.hpp's phase_input; beyond Table I). A time-invariant network cannot follow
  // the time-varying controllers it imitates where the state alone does not tell the step
  // (tests/badmm/experiments/policy_step_fit.py). false = off, the paper.
  bool phase_input = false;
  // The policy step's weight of the last time step relative to the first, a linear ramp
  // normalised to mean 1 (cnn::ramp_precisions_over_time), applied after precision_weighting.
  // The insertion is decided in the last steps, which the policy step fits worst (held-out
  // error at t = 15-19 two to three times that at t = 0-9). 1 = off: every step counts the same.
  double late_step_weight = 1.0;
  PoseRegressionSettings pose_regression;
  NetworkSelection network_selection = NetworkSelection::kLastIteration;
  int weight_average_networks = 4;  // K of NetworkSelection::kWeightAverage (fewer if the run is shorter)
  // With best_training_runs or best_float_and_int8_runs: this many targets drawn once, uniformly
  // over the training targets' box (std::mt19937_64 from train.seed), at which every candidate
  // also runs noiselessly (and its int8 form too with best_float_and_int8_runs); the record
  // counts those runs beside the vertices'. 0 = the vertices alone. Why: the vertices say
  // nothing of the square's interior, where Table VII tests; these targets are not its test
  // points (run_table7.sh draws those otherwise) but lie where they lie. Beyond the paper.
  int selection_targets = 0;
  // How a record with selection targets ranks (cnn.selection_rank), for the network selection
  // and for int8_tuning's training_runs choice alike. pooled (false, the default): every run
  // counts the same, the vertex and target placements added. vertices_first (true): the
  // placements at the training conditions first, then those at the selection targets, then the
  // mean distance over all runs. Why: pooled gives up a training vertex, which Table VII tests
  // as well, for any interior target; vertices_first uses the targets only among networks equal
  // at the vertices. Beyond the paper.
  bool selection_vertices_first = false;
};

// What the trajectory step's KL bound is measured against.
enum class TrustRegion {
  // The controller that was sampled: BADMM (the paper's ref. [12]), with the CNN's
  // linearisation entering the cost as a KL term of weight ν_t and Lagrange multipliers.
  kController,
  // The CNN's local linearisation on this round's samples, π̂ (badmm_policy_linearisation.hpp):
  // mirror-descent GPS (Montgomery & Levine, "Guided policy search via approximate mirror
  // descent", 2016; beyond the paper). The trajectory step minimises the task cost subject to
  // KL(p ‖ π̂) ≤ ε, so each new controller is a bounded improvement of what the network already
  // does; no multipliers, no ν_t. The step size adapts on π̂'s expected costs (see the trainer).
  // In the first iteration, before any policy step, the sampled controller is the centre.
  kPolicy,
};

bool parse_trust_region(const std::string& text, TrustRegion* out);

// How π̂ is obtained from the network on a round's samples.
enum class PolicyLinearisationMethod {
  kRegression,       // μπ regressed on x per step (badmm_policy_linearisation.hpp; public GPS)
  kNetworkJacobian,  // the network's own derivative in x (policy_jacobian_linearisation.hpp)
};

struct BadmmSettings {
  TrustRegion trust_region = TrustRegion::kController;
  // With trust_region: policy, a condition whose noiseless CNN run ends more than this much
  // farther from its target than its noiseless controller run (cm) is centred on the sampled
  // controller this round: a policy step that lost the condition would otherwise drag its
  // controller after it (measured: a network 44 cm off held its controller at 36–52 cm for
  // the rest of the run). Infinite (the default) = always π̂, mirror descent as published.
  double policy_centre_max_gap_cm = std::numeric_limits<double>::infinity();
  // With trust_region: policy, the first iteration whose trajectory step is centred on π̂;
  // the iterations before it are BADMM's (the sampled controller as the centre, with the
  // multipliers and ν_t). 1 (the default; iteration 0 has no trained network) is mirror
  // descent throughout. Why a later start: under π̂'s trust region the controllers converge
  // more slowly than under their own (tests/badmm/experiments/README.md, "Mirror descent");
  // measured ("After mirror descent"): starts at 6 and 9 did not raise Table VII, and three
  // mirror rounds after nine BADMM rounds took converged controllers 1.6-11.5 cm off.
  int policy_centre_from_iteration = 1;
  int inner_iterations = 1;  // trajectory/policy/dual alternations per sampling round
  BadmmDualConfig dual;
  PolicyLinearisationMethod linearisation_method = PolicyLinearisationMethod::kRegression;
  PolicyLinearisationConfig linearisation;  // the regression's (unused by the Jacobian)
};

struct SamplingSettings {
  SamplingScheme scheme = SamplingScheme::kEpsilonGreedy;
  double epsilon = 0.95;  // section II.C
  // Per condition and iteration, this many more CNN episodes whose states only the policy step
  // trains on, labelled by the controllers like every other state (DAgger, Ross et al. 2011:
  // the network learns the controllers' answer where it goes itself). The first is the noiseless
  // CNN run of the iteration when ε-greedy dropped it, the others run with the policy's noise.
  // They do not enter the dynamics fit, the cost or the dual step, and are not among the kept
  // trajectories of Table IV (counted apart). 0 = off, the paper.
  int label_runs = 0;
};

struct CnnTrainConfig {
  TrainConfig base;  // base.policy == "cnn"
  CnnTrainingSettings cnn;
  BadmmSettings badmm;
  SamplingSettings sampling;
};

// Loads a `policy: cnn` config; throws ConfigError naming the file and key for a bad key or
// value, or when the config is not `policy: cnn`.
CnnTrainConfig load_cnn_train_config(const std::string& path);

}  // namespace gpsplace::host
