// Supervised CNN policy training, eq. 11 (policy_trainer.hpp).
#include "cnn/policy_trainer.hpp"

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "cnn/torch_policy_module.hpp"

namespace gpsplace::cnn {

const char* policy_train_status_name(PolicyTrainStatus status) {
  switch (status) {
    case PolicyTrainStatus::kOk: return "kOk";
    case PolicyTrainStatus::kEmptySet: return "kEmptySet";
    case PolicyTrainStatus::kSizeMismatch: return "kSizeMismatch";
    case PolicyTrainStatus::kNonFiniteLoss: return "kNonFiniteLoss";
  }
  return "kUnknownPolicyTrainStatus";
}

namespace {

// The layers after the concat: FC2, FC3 and, with a linear skip, S. What the head steps train.
std::vector<torch::Tensor> head_parameters(TorchPolicyModule& module) {
  std::vector<torch::Tensor> params = module->fc2->parameters();
  for (const torch::Tensor& p : module->fc3->parameters()) params.push_back(p);
  if (module->skip) params.push_back(module->skip->weight);
  return params;
}

void set_step_size(torch::optim::Adam& optimiser, double step_size) {
  for (torch::optim::OptimizerParamGroup& group : optimiser.param_groups()) {
    group.options().set_lr(step_size);
  }
}

}  // namespace

// Adam over the network's parameters and, with pose regression, the pose head's (owned here:
// it belongs to training, not to the policy).
struct PolicyTrainer::Optimiser {
  Optimiser(TorchPolicyModule& module, const PolicyTrainerConfig& config) : lr(config.learning_rate) {
    if (module->target_head && config.pose_outputs == module->arch.target_outputs) {
      pose_head = module->target_head;  // the network's own estimate: the term trains what is exported
    } else if (config.pose_outputs > 0) {
      const int64_t features = static_cast<int64_t>(module->arch.image_feature_count());
      pose_head = torch::nn::Linear(features, static_cast<int64_t>(config.pose_outputs));
    }
    reset_moments(module);
  }
  // Everything Adam updates: the network's parameters, then the pose head's if it is the trainer's.
  std::vector<torch::Tensor> trained_parameters(TorchPolicyModule& module) const {
    std::vector<torch::Tensor> params = module->parameters();
    if (pose_head && (!module->target_head || pose_head.get() != module->target_head.get())) {
      for (const torch::Tensor& p : pose_head->parameters()) params.push_back(p);
    }
    return params;
  }
  void reset_moments(TorchPolicyModule& module) {
    adam = std::make_unique<torch::optim::Adam>(trained_parameters(module), torch::optim::AdamOptions(lr));
    head.reset();
  }
  // The head steps' Adam, created at the first head phase (own moments: the joint steps' moments
  // describe gradients through the image path too).
  torch::optim::Adam& head_adam(TorchPolicyModule& module) {
    if (!head) head = std::make_unique<torch::optim::Adam>(head_parameters(module), torch::optim::AdamOptions(lr));
    return *head;
  }
  double lr;
  torch::nn::Linear pose_head{nullptr};
  std::unique_ptr<torch::optim::Adam> adam;
  std::unique_ptr<torch::optim::Adam> head;
};

double adam_step_size(const PolicyTrainerConfig& config, size_t step, size_t steps) {
  if (config.final_learning_rate < 0.0 || steps < 2) return config.learning_rate;
  const double phase = static_cast<double>(std::min(step, steps - 1)) / static_cast<double>(steps - 1);
  return config.final_learning_rate +
         (config.learning_rate - config.final_learning_rate) * 0.5 * (1.0 + std::cos(M_PI * phase));
}

namespace {

bool sizes_match(const CnnArchitecture& arch, const PolicyTrainingSet& s) {
  const size_t dU = arch.action_dim;
  return s.images.size() == s.count * arch.image_bytes() &&
         s.joint_info.size() == s.count * arch.joint_dim &&
         s.target_action.size() == s.count * dU && s.precision.size() == s.count * dU * dU;
}

// 1/B sum_i 1/2 (mu_p,i - mu_pi,i)^T Quu_i (mu_p,i - mu_pi,i): eq. 11's data term.
// mean_action, target [B, dU]; precision [B, dU, dU].
torch::Tensor precision_weighted_error(const torch::Tensor& mean_action, const torch::Tensor& target,
                                       const torch::Tensor& precision) {
  const torch::Tensor d = (target - mean_action).unsqueeze(2);                       // [B, dU, 1]
  const torch::Tensor quad = d.transpose(1, 2).bmm(precision.bmm(d)).view({-1});  // d^T Q d
  return 0.5 * quad.mean();
}

// Eq. 11 on the samples `index` (all of them when empty).
torch::Tensor eq11_loss(TorchPolicyModule& module, const PolicyTrainingSet& s,
                        const std::vector<int64_t>& index, double weight_decay) {
  const CnnArchitecture& arch = module->arch;
  const int64_t dU = arch.action_dim;
  torch::Tensor images = image_tensor(arch, s.images.data(), s.count);
  torch::Tensor joints = joint_tensor(arch, s.joint_info.data(), s.count);
  torch::Tensor target = torch::from_blob(const_cast<float*>(s.target_action.data()),
                                          {static_cast<int64_t>(s.count), dU}, torch::kFloat32);
  torch::Tensor precision =
      torch::from_blob(const_cast<float*>(s.precision.data()),
                       {static_cast<int64_t>(s.count), dU, dU}, torch::kFloat32);
  if (!index.empty()) {
    const torch::Tensor idx = torch::tensor(index, torch::kInt64);
    images = images.index_select(0, idx);
    joints = joints.index_select(0, idx);
    target = target.index_select(0, idx);
    precision = precision.index_select(0, idx);
  }
  torch::Tensor loss = precision_weighted_error(module->forward(images, joints), target, precision);
  for (const torch::Tensor& w : module->regularised_weights()) {
    loss = loss + weight_decay * w.pow(2).sum();
  }
  return loss;
}

// FC2's input for every sample of the set, no gradient: the frozen image path's output,
// computed in chunks that bound the conv's activations. [count, Ncat].
torch::Tensor cached_fc2_inputs(TorchPolicyModule& module, const PolicyTrainingSet& s) {
  torch::NoGradGuard no_grad;
  const torch::Tensor images = image_tensor(module->arch, s.images.data(), s.count);
  const torch::Tensor joints = joint_tensor(module->arch, s.joint_info.data(), s.count);
  std::vector<torch::Tensor> parts;
  const int64_t chunk = 256, count = static_cast<int64_t>(s.count);
  for (int64_t first = 0; first < count; first += chunk) {
    const int64_t n = std::min(chunk, count - first);
    parts.push_back(module->fc2_input(module->image_features(images.narrow(0, first, n)), joints.narrow(0, first, n)));
  }
  return torch::cat(parts, 0);
}

bool pose_sizes_match(const CnnArchitecture& arch, size_t outputs, const PoseTrainingSet& p) {
  return p.outputs == outputs && p.images.size() == p.count * arch.image_bytes() &&
         p.position.size() == p.count * outputs;
}

// 1/B sum_i 1/2 ||head(features(o_i)) - p_i||^2 on the samples `index` (all when empty).
torch::Tensor pose_loss(TorchPolicyModule& module, torch::nn::Linear& head, const PoseTrainingSet& p,
                        const std::vector<int64_t>& index) {
  torch::Tensor images = image_tensor(module->arch, p.images.data(), p.count);
  torch::Tensor position = torch::from_blob(const_cast<float*>(p.position.data()),
                                            {static_cast<int64_t>(p.count), static_cast<int64_t>(p.outputs)},
                                            torch::kFloat32);
  if (!index.empty()) {
    const torch::Tensor idx = torch::tensor(index, torch::kInt64);
    images = images.index_select(0, idx);
    position = position.index_select(0, idx);
  }
  const torch::Tensor d = head->forward(module->image_features(images)) - position;
  return 0.5 * d.pow(2).sum(1).mean();
}

bool all_finite(const std::vector<torch::Tensor>& params) {
  for (const torch::Tensor& p : params) {
    if (!torch::isfinite(p).all().item<bool>()) return false;
  }
  return true;
}

// Draws `index.size()` samples without replacement from 0..count-1, reshuffling `order` each
// epoch; `cursor == order.size()` starts a new epoch.
void next_minibatch(std::mt19937_64& rng, std::vector<int64_t>& order, size_t& cursor, std::vector<int64_t>& index) {
  for (int64_t& i : index) {
    if (cursor == order.size()) {
      std::shuffle(order.begin(), order.end(), rng);
      cursor = 0;
    }
    i = order[cursor++];
  }
}

// The head phase (PolicyTrainerConfig::head_iterations): Adam steps on FC2, FC3 and S alone,
// on FC2 inputs cached once from the frozen image path. Minibatches continue the joint steps'
// epoch (order, cursor). Counts kept steps and the last loss in *report.
PolicyTrainStatus head_steps(TorchPolicyModule& module, torch::optim::Adam& adam, const PolicyTrainingSet& set,
                             const PolicyTrainerConfig& config, std::mt19937_64& rng, std::vector<int64_t>& order,
                             size_t& cursor, PolicyTrainReport* report) {
  const int64_t dU = static_cast<int64_t>(module->arch.action_dim), count = static_cast<int64_t>(set.count);
  const torch::Tensor x = cached_fc2_inputs(module, set);
  const torch::Tensor target =
      torch::from_blob(const_cast<float*>(set.target_action.data()), {count, dU}, torch::kFloat32);
  const torch::Tensor precision =
      torch::from_blob(const_cast<float*>(set.precision.data()), {count, dU, dU}, torch::kFloat32);
  std::vector<torch::Tensor> weights = {module->fc2->weight, module->fc3->weight};  // lambda's share
  if (module->skip) weights.push_back(module->skip->weight);
  const std::vector<torch::Tensor> params = head_parameters(module);
  const size_t wanted = config.head_batch_size > 0 ? config.head_batch_size : config.batch_size;
  std::vector<int64_t> index(std::max<size_t>(1, std::min(wanted, set.count)));
  for (size_t it = 0; it < config.head_iterations; ++it) {
    next_minibatch(rng, order, cursor, index);
    set_step_size(adam, adam_step_size(config, it, config.head_iterations));
    adam.zero_grad();
    const torch::Tensor idx = torch::tensor(index, torch::kInt64);
    torch::Tensor loss = precision_weighted_error(module->head(x.index_select(0, idx)), target.index_select(0, idx),
                                                  precision.index_select(0, idx));
    for (const torch::Tensor& w : weights) loss = loss + config.weight_decay * w.pow(2).sum();
    const double value = loss.item<double>();
    if (!std::isfinite(value)) return PolicyTrainStatus::kNonFiniteLoss;
    loss.backward();
    adam.step();
    if (!all_finite(params)) return PolicyTrainStatus::kNonFiniteLoss;
    report->last_head_loss = value;
    ++report->head_iterations;
  }
  return PolicyTrainStatus::kOk;
}

std::vector<torch::Tensor> clone_all(const std::vector<torch::Tensor>& params) {
  std::vector<torch::Tensor> out;
  for (const torch::Tensor& p : params) out.push_back(p.detach().clone());
  return out;
}

}  // namespace

// libtorch allocates every step's activations and gradients afresh (MB-sized blocks: conv1's
// output alone is batch × 12 × 62 × 62 floats at 64×64 pixels). glibc serves blocks above its
// mmap threshold (128 KiB at start, raised only as mapped blocks are freed) with fresh mappings
// and unmaps them on free, so each Adam step page-faults its tensors in again: measured with
// `perf record`, a quarter of the first policy step's time was page faults. Raising the
// threshold and the trim threshold keeps freed blocks in the heap for the next step. glibc
// process setting, applied once; it changes speed and memory reuse, never results.
static void keep_training_blocks_in_the_heap() {
  static const bool applied = [] {
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    return true;
  }();
  (void)applied;
}

PolicyTrainer::PolicyTrainer(CnnPolicyNet* net, const PolicyTrainerConfig& config)
    : net_(net), config_(config), rng_(config.seed) {
  keep_training_blocks_in_the_heap();
  optimiser_ = std::make_unique<Optimiser>(net_->impl().module, config_);
}

PolicyTrainer::~PolicyTrainer() = default;

PolicyTrainReport PolicyTrainer::train(const PolicyTrainingSet& set, const PoseTrainingSet* pose) {
  PolicyTrainReport report;
  TorchPolicyModule& module = net_->impl().module;
  if (set.count == 0) {
    report.status = PolicyTrainStatus::kEmptySet;
    return report;
  }
  if (!sizes_match(module->arch, set)) {
    report.status = PolicyTrainStatus::kSizeMismatch;
    return report;
  }
  torch::nn::Linear& head = optimiser_->pose_head;
  const bool with_pose = head && config_.pose_weight > 0.0 && pose != nullptr && pose->count > 0;
  if (with_pose && !pose_sizes_match(module->arch, config_.pose_outputs, *pose)) {
    report.status = PolicyTrainStatus::kSizeMismatch;
    return report;
  }
  at::set_num_threads(1);
  const CnnFloatWeights before = net_->weights();
  const std::vector<torch::Tensor> head_before = head ? clone_all(head->parameters()) : std::vector<torch::Tensor>{};
  const size_t batch = std::max<size_t>(1, std::min(config_.batch_size, set.count));
  std::vector<int64_t> order(set.count);
  std::iota(order.begin(), order.end(), int64_t{0});
  size_t cursor = set.count;  // forces a shuffle on the first step
  std::vector<int64_t> index(batch);
  const size_t pose_batch = with_pose ? std::max<size_t>(1, std::min(config_.batch_size, pose->count)) : 0;
  std::vector<int64_t> pose_order(with_pose ? pose->count : 0);
  std::iota(pose_order.begin(), pose_order.end(), int64_t{0});
  size_t pose_cursor = pose_order.size();
  std::vector<int64_t> pose_index(pose_batch);
  const std::vector<torch::Tensor> params = optimiser_->trained_parameters(module);
  for (size_t it = 0; it < config_.iterations; ++it) {
    next_minibatch(rng_, order, cursor, index);
    set_step_size(*optimiser_->adam, adam_step_size(config_, it, config_.iterations));
    optimiser_->adam->zero_grad();
    torch::Tensor loss = eq11_loss(module, set, index, config_.weight_decay);
    double pose_value = 0.0;
    if (with_pose) {
      next_minibatch(rng_, pose_order, pose_cursor, pose_index);
      const torch::Tensor term = pose_loss(module, head, *pose, pose_index);
      pose_value = term.item<double>();
      loss = loss + config_.pose_weight * term;
    }
    const double value = loss.item<double>();
    if (!std::isfinite(value)) {
      report.status = PolicyTrainStatus::kNonFiniteLoss;
      break;
    }
    loss.backward();
    optimiser_->adam->step();
    if (!all_finite(params)) {
      report.status = PolicyTrainStatus::kNonFiniteLoss;
      break;
    }
    if (it == 0) report.first_loss = value;
    report.last_loss = value;
    report.last_pose_loss = pose_value;
    ++report.iterations;
  }
  if (report.status == PolicyTrainStatus::kOk && config_.head_iterations > 0) {
    report.status = head_steps(module, optimiser_->head_adam(module), set, config_, rng_, order, cursor, &report);
  }
  if (report.status == PolicyTrainStatus::kOk) {
    const ActionRms rms = action_rms(*net_, set, set.count);
    report.action_rms_error = rms.error;
    report.target_rms = rms.target;
    if (with_pose) report.pose_rms_error = pose_rms(*pose);
  }
  if (report.status != PolicyTrainStatus::kOk) {
    net_->set_weights(before);
    if (head) {
      torch::NoGradGuard no_grad;
      const std::vector<torch::Tensor> now = head->parameters();
      for (size_t i = 0; i < now.size(); ++i) now[i].copy_(head_before[i]);
    }
    optimiser_->reset_moments(module);
    report.iterations = 0;
    report.head_iterations = 0;
  }
  return report;
}

double PolicyTrainer::loss(const PolicyTrainingSet& set) const {
  TorchPolicyModule& module = net_->impl().module;
  if (set.count == 0 || !sizes_match(module->arch, set)) return std::nan("");
  torch::NoGradGuard no_grad;
  return eq11_loss(module, set, {}, config_.weight_decay).item<double>();
}

double PolicyTrainer::pose_rms(const PoseTrainingSet& pose) const {
  TorchPolicyModule& module = net_->impl().module;
  torch::nn::Linear& head = optimiser_->pose_head;
  if (!head || pose.count == 0 || !pose_sizes_match(module->arch, config_.pose_outputs, pose)) return std::nan("");
  torch::NoGradGuard no_grad;
  // pose_loss is 1/2 the mean squared norm: the RMS per component is sqrt(2 loss / outputs).
  double sum = 0.0;
  const size_t chunk = 256;  // bounds the activations of one forward pass
  for (size_t first = 0; first < pose.count; first += chunk) {
    const size_t n = std::min(chunk, pose.count - first);
    std::vector<int64_t> index(n);
    std::iota(index.begin(), index.end(), static_cast<int64_t>(first));
    sum += pose_loss(module, head, pose, index).item<double>() * static_cast<double>(n);
  }
  return std::sqrt(2.0 * sum / (static_cast<double>(pose.count) * static_cast<double>(pose.outputs)));
}

ActionRms action_rms(const CnnPolicyNet& net, const PolicyTrainingSet& set, size_t count) {
  ActionRms rms;
  count = std::min(count, set.count);
  if (count == 0) return rms;
  const std::vector<float> mean = net.forward(set.images.data(), set.joint_info.data(), count);
  double err2 = 0.0, tgt2 = 0.0;
  for (size_t i = 0; i < mean.size(); ++i) {
    const double d = static_cast<double>(set.target_action[i]) - mean[i];
    err2 += d * d;
    tgt2 += static_cast<double>(set.target_action[i]) * set.target_action[i];
  }
  rms.error = std::sqrt(err2 / static_cast<double>(mean.size()));
  rms.target = std::sqrt(tgt2 / static_cast<double>(mean.size()));
  return rms;
}

void make_precisions_isotropic(PolicyTrainingSet* set, size_t action_dim) {
  const size_t n = set->count, dU = action_dim;
  if (n == 0 || set->precision.size() != n * dU * dU) return;
  double trace_sum = 0.0;
  for (size_t i = 0; i < n; ++i)
    for (size_t a = 0; a < dU; ++a) trace_sum += set->precision[(i * dU + a) * dU + a];
  const float scale = static_cast<float>(trace_sum / (static_cast<double>(n) * dU));
  for (size_t i = 0; i < n; ++i)
    for (size_t a = 0; a < dU; ++a)
      for (size_t b = 0; b < dU; ++b) set->precision[(i * dU + a) * dU + b] = a == b ? scale : 0.0f;
}

bool ramp_precisions_over_time(PolicyTrainingSet* set, const std::vector<int>& time_step, int horizon,
                               double final_weight, size_t action_dim) {
  const size_t n = set->count, dU = action_dim;
  if (time_step.size() != n || set->precision.size() != n * dU * dU || horizon < 1 ||
      !(final_weight >= 1.0)) {
    return false;
  }
  for (int t : time_step) {
    if (t < 0 || t >= horizon) return false;
  }
  const double slope = horizon > 1 ? (final_weight - 1.0) / (horizon - 1) : 0.0;
  const double mean = horizon > 1 ? 1.0 + 0.5 * (final_weight - 1.0) : 1.0;
  for (size_t i = 0; i < n; ++i) {
    const float w = static_cast<float>((1.0 + slope * time_step[i]) / mean);
    float* q = set->precision.data() + i * dU * dU;
    for (size_t e = 0; e < dU * dU; ++e) q[e] *= w;
  }
  return true;
}

bool policy_covariance_from_precisions(const float* precision, size_t count, size_t action_dim,
                                       Eigen::MatrixXd* covariance) {
  if (count == 0 || precision == nullptr || covariance == nullptr) return false;
  const size_t n = action_dim;
  Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(n, n);
  for (size_t s = 0; s < count; ++s) {
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) mean(i, j) += precision[(s * n + i) * n + j];
    }
  }
  mean /= static_cast<double>(count);
  mean = 0.5 * (mean + mean.transpose());  // symmetrise float round-off
  const Eigen::LLT<Eigen::MatrixXd> llt(mean);
  if (llt.info() != Eigen::Success || !mean.allFinite()) return false;
  Eigen::MatrixXd inv = llt.solve(Eigen::MatrixXd::Identity(n, n));
  *covariance = 0.5 * (inv + inv.transpose());
  return true;
}

}  // namespace gpsplace::cnn
