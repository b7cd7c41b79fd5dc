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

struct PolicyTrainer::Optimiser {
  Optimiser(TorchPolicyModule& module, double lr)
      : adam(module->parameters(), torch::optim::AdamOptions(lr)) {}
  torch::optim::Adam adam;
};

namespace {

bool sizes_match(const CnnArchitecture& arch, const PolicyTrainingSet& s) {
  const size_t dU = arch.action_dim;
  return s.images.size() == s.count * arch.image_bytes() &&
         s.joint_info.size() == s.count * arch.joint_dim &&
         s.target_action.size() == s.count * dU && s.precision.size() == s.count * dU * dU;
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
  const torch::Tensor mean_action = module->forward(images, joints);
  const torch::Tensor d = (target - mean_action).unsqueeze(2);               // [B, dU, 1]
  const torch::Tensor quad = d.transpose(1, 2).bmm(precision.bmm(d)).view({-1});  // d^T Q d
  torch::Tensor loss = 0.5 * quad.mean();
  for (const torch::Tensor& w : module->regularised_weights()) {
    loss = loss + weight_decay * w.pow(2).sum();
  }
  return loss;
}

bool all_finite(TorchPolicyModule& module) {
  for (const torch::Tensor& p : module->parameters()) {
    if (!torch::isfinite(p).all().item<bool>()) return false;
  }
  return true;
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
  optimiser_ = std::make_unique<Optimiser>(net_->impl().module, config_.learning_rate);
}

PolicyTrainer::~PolicyTrainer() = default;

PolicyTrainReport PolicyTrainer::train(const PolicyTrainingSet& set) {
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
  at::set_num_threads(1);
  const CnnFloatWeights before = net_->weights();
  const size_t batch = std::max<size_t>(1, std::min(config_.batch_size, set.count));
  std::vector<int64_t> order(set.count);
  std::iota(order.begin(), order.end(), int64_t{0});
  size_t cursor = set.count;  // forces a shuffle on the first step
  std::vector<int64_t> index(batch);
  for (size_t it = 0; it < config_.iterations; ++it) {
    for (size_t b = 0; b < batch; ++b) {
      if (cursor == set.count) {
        std::shuffle(order.begin(), order.end(), rng_);
        cursor = 0;
      }
      index[b] = order[cursor++];
    }
    optimiser_->adam.zero_grad();
    torch::Tensor loss = eq11_loss(module, set, index, config_.weight_decay);
    const double value = loss.item<double>();
    if (!std::isfinite(value)) {
      report.status = PolicyTrainStatus::kNonFiniteLoss;
      break;
    }
    loss.backward();
    optimiser_->adam.step();
    if (!all_finite(module)) {
      report.status = PolicyTrainStatus::kNonFiniteLoss;
      break;
    }
    if (it == 0) report.first_loss = value;
    report.last_loss = value;
    ++report.iterations;
  }
  if (report.status == PolicyTrainStatus::kOk) {
    const ActionRms rms = action_rms(*net_, set, set.count);
    report.action_rms_error = rms.error;
    report.target_rms = rms.target;
  }
  if (report.status != PolicyTrainStatus::kOk) {
    net_->set_weights(before);
    optimiser_ = std::make_unique<Optimiser>(module, config_.learning_rate);
    report.iterations = 0;
  }
  return report;
}

double PolicyTrainer::loss(const PolicyTrainingSet& set) const {
  TorchPolicyModule& module = net_->impl().module;
  if (set.count == 0 || !sizes_match(module->arch, set)) return std::nan("");
  torch::NoGradGuard no_grad;
  return eq11_loss(module, set, {}, config_.weight_decay).item<double>();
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
