#pragma once
// Supervised training of the CNN policy on the controllers' action distributions (paper
// section III.C, eq. 11): minimise over the network weights
//   L = 1/B sum_i 1/2 (mu_p,i - mu_pi(o_i))^T Quu_i (mu_p,i - mu_pi(o_i)) + lambda * sum_W ||W||^2
// with lambda = 0.005 on the conv and linear weights only (not the biases: a bias shifts an
// output, it does not add capacity, and penalising it would bias the mean action), by Adam on
// minibatches. Data arrive as plain host arrays; no libtorch in this header.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "cnn/policy_net.hpp"

namespace gpsplace::cnn {

// One training set: `count` samples (the controllers' time steps).
struct PolicyTrainingSet {
  size_t count = 0;
  std::vector<uint8_t> images;        // count x H x W x C (HWC bytes)
  std::vector<float> joint_info;      // count x J
  std::vector<float> target_action;   // count x dU: mu_p, the controller's mean action (rad)
  std::vector<float> precision;       // count x dU x dU: Quu, row-major, symmetric PSD
};

// Images labelled with where the target is, not with an action (cnn.pose_regression): the
// auxiliary task of Levine et al.'s pose pretraining, here trained jointly with eq. 11. `outputs`
// label components per image, normalised so the training targets' box spans [-1, 1]
// (host/train/target_position_images.hpp).
struct PoseTrainingSet {
  size_t count = 0;
  size_t outputs = 0;
  std::vector<uint8_t> images;  // count x H x W x C (HWC bytes)
  std::vector<float> position;  // count x outputs
};

struct PolicyTrainerConfig {
  double learning_rate = 1e-3;  // Adam's step size at the first Adam step of a train() call
  // Adam's step size at the last step of a train() call, reached by a half cosine from
  // learning_rate (adam_step_size); negative = learning_rate, a constant step size. A decaying
  // step lets the last steps settle below the noise floor a constant step leaves on minibatches
  // of 25 (the fit the policy is exported with).
  double final_learning_rate = -1.0;
  double weight_decay = 0.005;  // lambda of eq. 11
  size_t batch_size = 25;       // samples per Adam step (capped at the set size)
  size_t iterations = 100;      // Adam steps per train() call
  uint64_t seed = 1;            // minibatch order
  // Target-position regression: with pose_outputs > 0 the trainer owns a linear head from the
  // image features (the tensor the joints are concatenated to) to pose_outputs numbers, and
  // every Adam step adds
  //   pose_weight * 1/B sum_i 1/2 ||head(features(o_i)) - p_i||^2
  // on a minibatch of the PoseTrainingSet passed to train(). The head is not part of the policy
  // (nothing of it is exported); it shapes the image path so that its features say where the
  // target is between the training targets. Not weight-decayed (it has no capacity to spare).
  // A network with a target estimate (architecture.target_outputs == pose_outputs) brings its
  // own head, T of p̂ = T f + t: the term then trains that, and it is part of the policy.
  size_t pose_outputs = 0;
  double pose_weight = 0.0;
  // Head steps (cnn.head_train_steps): after the `iterations` steps on the whole network, this
  // many more Adam steps on the layers after the concat alone (FC2, FC3 and S), with the image
  // path frozen: FC2's input is computed once per sample and cached, so a step costs the MLP
  // only (microseconds against the conv's milliseconds). The same eq. 11 with lambda on FC2's,
  // FC3's and S's weights; own Adam moments, kept across train() calls; minibatches of
  // head_batch_size (0 = batch_size). Why: the head underfits its targets after the joint steps
  // (tests/badmm/experiments/policy_step_fit.py) and a wider head needs more steps than the
  // conv's cost allows.
  size_t head_iterations = 0;
  size_t head_batch_size = 0;
};

// Adam's step size at step `step` (0-based) of a train() call of `steps` steps:
//   lr_i = lr_f + (lr_0 - lr_f) (1 + cos(pi i / (steps - 1))) / 2,
// lr_0 at the first step and lr_f at the last; lr_0 throughout when final_learning_rate < 0 or
// steps < 2.
double adam_step_size(const PolicyTrainerConfig& config, size_t step, size_t steps);

enum class PolicyTrainStatus {
  kOk,
  kEmptySet,
  kSizeMismatch,     // array sizes disagree with count and the architecture
  kNonFiniteLoss,    // NaN/Inf loss or weights: the weights before the call are restored
};
const char* policy_train_status_name(PolicyTrainStatus status);

struct PolicyTrainReport {
  PolicyTrainStatus status = PolicyTrainStatus::kOk;
  size_t iterations = 0;     // Adam steps taken (and kept)
  double first_loss = 0.0;   // minibatch loss of the first step
  double last_loss = 0.0;    // minibatch loss of the last step
  // After the last step, over the whole set, without the precision weighting (rad): the RMS of
  // mu_p - mu_pi(o) over every sample and action component, and the RMS of mu_p itself. Their
  // ratio says how much of the controllers' behaviour the network reproduces.
  double action_rms_error = 0.0;
  double target_rms = 0.0;
  // With a pose set: RMS of head(features(o)) - p over the whole set after the last step
  // (normalised units, PoseTrainingSet), and the minibatch pose term of the last step.
  double pose_rms_error = 0.0;
  double last_pose_loss = 0.0;
  // Head steps taken (kept) and the minibatch loss of the last one (eq. 11 with lambda on the
  // head's weights only); action_rms_error is measured after them.
  size_t head_iterations = 0;
  double last_head_loss = 0.0;
};

class PolicyTrainer {
 public:
  // `net` must outlive the trainer. The Adam state persists across train() calls.
  PolicyTrainer(CnnPolicyNet* net, const PolicyTrainerConfig& config);
  ~PolicyTrainer();

  // config.iterations Adam steps on minibatches drawn without replacement (reshuffled each
  // epoch), then config.head_iterations on the head alone. On a non-finite loss or weight in
  // either phase the network (and the pose head) is restored to its state at the call and the
  // Adam moments are reset. `pose` (optional; used only with
  // config.pose_outputs > 0 and pose_weight > 0) adds the target-position term; its outputs
  // must equal config.pose_outputs and its images the architecture's size (kSizeMismatch).
  PolicyTrainReport train(const PolicyTrainingSet& set, const PoseTrainingSet* pose = nullptr);

  // RMS of the pose head's error over `pose` (normalised units), no update. NaN without a head
  // or on a size mismatch. For held-out images: does the image path place unseen targets?
  double pose_rms(const PoseTrainingSet& pose) const;

  // Full-set loss L (eq. 11 with the weight term), no update. NaN on a size mismatch.
  double loss(const PolicyTrainingSet& set) const;

 private:
  struct Optimiser;
  CnnPolicyNet* net_;
  PolicyTrainerConfig config_;
  std::mt19937_64 rng_;
  std::unique_ptr<Optimiser> optimiser_;
};

// Over the first `count` samples of `set`, every action component, without the precision
// weighting (rad): the RMS of mu_p - mu_pi(o) and the RMS of mu_p. Their ratio is the part of
// the controllers' behaviour the network does not reproduce.
struct ActionRms {
  double error = 0.0;
  double target = 0.0;
};
ActionRms action_rms(const CnnPolicyNet& net, const PolicyTrainingSet& set, size_t count);

// cnn.precision_weighting: isotropic. Replaces every sample's precision by s*I with s the set's
// mean tr(Quu)/dU: a plain squared action error at eq. 11's scale (so lambda keeps its meaning).
void make_precisions_isotropic(PolicyTrainingSet* set, size_t action_dim);

// cnn.late_step_weight: scales sample i's precision by w(t_i), a linear ramp over the horizon T
// from 1 at t = 0 to final_weight at t = T - 1, divided by the ramp's mean over the T steps,
//   w(t) = (1 + (W - 1) t / (T - 1)) / (1 + (W - 1) / 2),
// so eq. 11's loss keeps its scale (and lambda its meaning) when every step has as many samples.
// time_step: set->count entries in [0, T). Returns false (set unchanged) on a size mismatch, a
// step outside [0, T) or W < 1.
bool ramp_precisions_over_time(PolicyTrainingSet* set, const std::vector<int>& time_step, int horizon,
                               double final_weight, size_t action_dim);

// The policy covariance of BADMM's policy step: the inverse of the mean precision,
// Sigma_pi = (1/N sum_i Quu_i)^-1. precision: count x dU x dU row-major. Returns false (and
// leaves *covariance unchanged) if count == 0 or the mean is not positive definite.
bool policy_covariance_from_precisions(const float* precision, size_t count, size_t action_dim,
                                       Eigen::MatrixXd* covariance);

}  // namespace gpsplace::cnn
