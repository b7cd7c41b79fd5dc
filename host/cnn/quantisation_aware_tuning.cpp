// Quantisation-aware fine-tuning (quantisation_aware_tuning.hpp).
#include "cnn/quantisation_aware_tuning.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "cnn/torch_policy_module.hpp"

namespace gpsplace::cnn {

const char* tuning_status_name(TuningStatus status) {
  switch (status) {
    case TuningStatus::kOk: return "kOk";
    case TuningStatus::kEmptySet: return "kEmptySet";
    case TuningStatus::kUnsupported: return "kUnsupported";
    case TuningStatus::kNonFiniteLoss: return "kNonFiniteLoss";
  }
  return "kUnknownTuningStatus";
}

namespace {

// One activation grid: real = scale (q - zero_point), q in [lo, hi].
struct Grid {
  double scale = 1.0;
  int64_t zero_point = 0;
  int64_t lo = -128, hi = 127;
};

Grid grid_of(const TensorQuantisation& q, uint32_t bits) {
  Grid g;
  g.scale = q.scale;
  g.zero_point = q.zero_point;
  g.lo = -(int64_t{1} << (bits - 1));
  g.hi = (int64_t{1} << (bits - 1)) - 1;
  return g;
}

// x rounded to the grid in the forward pass; d/dx = 1 inside the grid's range, 0 where it
// saturates (the straight-through estimator).
torch::Tensor round_to_grid(const torch::Tensor& x, const Grid& g) {
  const double lo = static_cast<double>(g.lo - g.zero_point) * g.scale;
  const double hi = static_cast<double>(g.hi - g.zero_point) * g.scale;
  const torch::Tensor rounded =
      ((x.detach() / g.scale).round() + static_cast<double>(g.zero_point))
          .clamp(static_cast<double>(g.lo), static_cast<double>(g.hi))
          .sub(static_cast<double>(g.zero_point))
          .mul(g.scale);
  const torch::Tensor inside = ((x.detach() >= lo) & (x.detach() <= hi)).to(x.scalar_type());
  return rounded + (x - x.detach()) * inside;
}

// Symmetric per-output-channel int8 weights (dimension 0 = output channel), scale max|w_c| / 127
// of the current weights, as quantise_cnn rounds them; gradient straight through.
torch::Tensor round_weights(const torch::Tensor& w) {
  const torch::Tensor flat = w.detach().flatten(1);
  std::vector<int64_t> shape(static_cast<size_t>(w.dim()), 1);
  shape[0] = w.size(0);
  const torch::Tensor scale = (flat.abs().amax(1) / 127.0).clamp_min(1e-12).reshape(shape);
  const torch::Tensor rounded = (w.detach() / scale).round().clamp(-127.0, 127.0) * scale;
  return rounded + (w - w.detach());
}

torch::Tensor parameter(const std::vector<float>& values, std::vector<int64_t> shape) {
  return torch::tensor(values, torch::kFloat32).reshape(shape).clone().set_requires_grad(true);
}

std::vector<float> values_of(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

// The deployable network as tensors, with and without the int8 model's rounding.
struct RoundedNetwork {
  CnnArchitecture arch;
  torch::Tensor conv1_w, conv1_b, conv2_w, conv2_b, log_gain, fc1_w, fc1_b, fc2_w, fc2_b, fc3_w, fc3_b;
  torch::Tensor image_mean, image_std, joint_mean, joint_std, grid_x, grid_y;
  // [1, Ncat]: 0 for FC2's all-zero input columns (robot inputs the network was trained not to
  // read, CnnPolicyNet::set_unread_robot_inputs), 1 elsewhere; their gradient is masked so that
  // tuning cannot start reading them.
  torch::Tensor fc2_column_mask;
  Grid input, conv1_out, conv2_out, points, concat, fc2_out;

  RoundedNetwork(const CnnFloatWeights& w, const CnnInt8Model& m, const ObservationNormalisation& n)
      : arch(w.architecture) {
    const int64_t C = arch.image_channels, C1 = arch.conv1_channels, C2 = arch.conv2_channels;
    conv1_w = parameter(w.conv1_weight, {C1, C, 3, 3});
    conv1_b = parameter(w.conv1_bias, {C1});
    conv2_w = parameter(w.conv2_weight, {C2, C1, 3, 3});
    conv2_b = parameter(w.conv2_bias, {C2});
    if (arch.soft_argmax) {
      log_gain = torch::log(torch::tensor(w.softmax_gain, torch::kFloat32)).set_requires_grad(true);
      soft_argmax_grids(cnn_feature_height(arch.dims()), cnn_feature_width(arch.dims()), &grid_x, &grid_y);
    }
    const int64_t F1 = arch.fc1_outputs, F2 = arch.fc2_outputs, A = arch.action_dim;
    if (F1 > 0) {
      fc1_w = parameter(w.fc1_weight, {F1, static_cast<int64_t>(arch.flat_features())});
      fc1_b = parameter(w.fc1_bias, {F1});
    }
    fc2_w = parameter(w.fc2_weight, {F2, static_cast<int64_t>(arch.concat_inputs())});
    fc2_b = parameter(w.fc2_bias, {F2});
    fc2_column_mask = (fc2_w.detach().abs().amax(0, true) > 0).to(torch::kFloat32);
    fc3_w = parameter(w.fc3_weight, {A, F2});
    fc3_b = parameter(w.fc3_bias, {A});
    image_mean = torch::tensor(n.image_mean, torch::kFloat32).reshape({1, C, 1, 1});
    image_std = torch::tensor(n.image_std, torch::kFloat32).reshape({1, C, 1, 1});
    const int64_t J = arch.joint_dim;
    joint_mean = torch::tensor(n.joint_mean, torch::kFloat32).reshape({1, J});
    joint_std = torch::tensor(n.joint_std, torch::kFloat32).reshape({1, J});
    // The grids quantise_cnn chose: the image path int8, the head's tensors at head_bits; the
    // features before FC1 are int8, or the concat itself without FC1.
    const uint32_t head = m.head_bits;
    input = grid_of(m.tensors[kCnnQuantInput], 8);
    conv1_out = grid_of(m.tensors[kCnnQuantConv1Out], 8);
    conv2_out = grid_of(m.tensors[kCnnQuantConv2Out], arch.soft_argmax || F1 > 0 ? 8 : head);
    points = grid_of(m.tensors[kCnnQuantFeaturePoints], F1 > 0 ? 8 : head);
    concat = grid_of(m.tensors[kCnnQuantConcat], head);
    fc2_out = grid_of(m.tensors[kCnnQuantFc2Out], head);
  }

  std::vector<torch::Tensor> parameters() const {
    std::vector<torch::Tensor> p{conv1_w, conv1_b, conv2_w, conv2_b, fc2_w, fc2_b, fc3_w, fc3_b};
    if (log_gain.defined()) p.push_back(log_gain);
    if (fc1_w.defined()) {
      p.push_back(fc1_w);
      p.push_back(fc1_b);
    }
    return p;
  }

  // images [B, H, W, C] uint8, joints [B, J] -> actions [B, A] (rad). rounded = false: the float
  // network (cnn_float_reference.hpp); true: every quantised tensor on its grid.
  torch::Tensor forward(const torch::Tensor& images_u8, const torch::Tensor& joints, bool rounded) const {
    auto act = [rounded](const torch::Tensor& x, const Grid& g) { return rounded ? round_to_grid(x, g) : x; };
    auto wt = [rounded](const torch::Tensor& w) { return rounded ? round_weights(w) : w; };
    namespace F = torch::nn::functional;
    torch::Tensor x = images_u8.permute({0, 3, 1, 2}).to(torch::kFloat32).div(255.0f);
    x = act((x - image_mean) / image_std, input);
    x = act(torch::relu(F::conv2d(x, wt(conv1_w), F::Conv2dFuncOptions().bias(conv1_b).padding(1))), conv1_out);
    x = torch::max_pool2d(x, 2);
    x = act(torch::relu(F::conv2d(x, wt(conv2_w), F::Conv2dFuncOptions().bias(conv2_b).padding(1))), conv2_out);
    if (arch.pool_after_conv2) x = torch::max_pool2d(x, 2);  // commutes with the rounding
    torch::Tensor features;
    if (arch.soft_argmax) {
      features = act(soft_argmax_points(x, log_gain.exp(), grid_x, grid_y), points);
    } else {
      features = x.flatten(1);
    }
    if (fc1_w.defined()) features = act(torch::relu(F::linear(features, wt(fc1_w), fc1_b)), concat);
    const torch::Tensor j = act((joints - joint_mean) / joint_std, concat);
    const torch::Tensor h = act(torch::relu(F::linear(torch::cat({features, j}, 1), wt(fc2_w), fc2_b)), fc2_out);
    return F::linear(h, wt(fc3_w), fc3_b);
  }

  CnnFloatWeights weights(const CnnFloatWeights& like) const {
    CnnFloatWeights w = like;
    w.conv1_weight = values_of(conv1_w);
    w.conv1_bias = values_of(conv1_b);
    w.conv2_weight = values_of(conv2_w);
    w.conv2_bias = values_of(conv2_b);
    if (log_gain.defined()) w.softmax_gain = values_of(log_gain.exp());
    if (fc1_w.defined()) {
      w.fc1_weight = values_of(fc1_w);
      w.fc1_bias = values_of(fc1_b);
    }
    w.fc2_weight = values_of(fc2_w);
    w.fc2_bias = values_of(fc2_b);
    w.fc3_weight = values_of(fc3_w);
    w.fc3_bias = values_of(fc3_b);
    return w;
  }
};

bool same_shape(const CnnArchitecture& a, const CnnArchitecture& b) {
  return a.image_height == b.image_height && a.image_width == b.image_width && a.image_channels == b.image_channels &&
         a.conv1_channels == b.conv1_channels && a.conv2_channels == b.conv2_channels &&
         a.pool_after_conv2 == b.pool_after_conv2 && a.fc1_outputs == b.fc1_outputs && a.joint_dim == b.joint_dim &&
         a.fc2_outputs == b.fc2_outputs && a.action_dim == b.action_dim && a.soft_argmax == b.soft_argmax;
}

}  // namespace

TuningStatus tune_for_quantisation(const CnnFloatWeights& deployable, const CnnInt8Model& calibrated,
                                   const ObservationNormalisation& normalisation, const uint8_t* images,
                                   const float* joint_info, size_t count, const QuantisationAwareTuningConfig& config,
                                   CnnFloatWeights* tuned, QuantisationAwareTuningReport* report, std::string* error,
                                   std::vector<TuningCheckpoint>* checkpoints) {
  const CnnArchitecture& a = deployable.architecture;
  if (count == 0) {
    *error = "quantisation-aware tuning: no observations";
    return TuningStatus::kEmptySet;
  }
  if (a.linear_skip || a.target_outputs > 0) {
    *error = "quantisation-aware tuning: tune the deployable_weights (no linear skip, no target estimate)";
    return TuningStatus::kUnsupported;
  }
  if (!same_shape(a, calibrated.architecture)) {
    *error = "quantisation-aware tuning: the int8 model is of another architecture";
    return TuningStatus::kUnsupported;
  }
  if (!calibrated.fc2_channel_scale.empty()) {
    *error = "quantisation-aware tuning: not with per-channel FC2 output scales (calibration_fc2_scales)";
    return TuningStatus::kUnsupported;
  }
  torch::NoGradGuard outer_no_grad;  // re-enabled around the steps
  RoundedNetwork net(deployable, calibrated, normalisation);
  const int64_t n = static_cast<int64_t>(count);
  const torch::Tensor all_images =
      torch::from_blob(const_cast<uint8_t*>(images),
                       {n, a.image_height, a.image_width, a.image_channels}, torch::kUInt8);
  const torch::Tensor all_joints =
      torch::from_blob(const_cast<float*>(joint_info), {n, static_cast<int64_t>(a.joint_dim)}, torch::kFloat32);

  // The float network's actions: the targets, computed once in chunks.
  const int64_t chunk = 256;
  auto over_set = [&](bool rounded) {
    std::vector<torch::Tensor> parts;
    for (int64_t s = 0; s < n; s += chunk) {
      const int64_t e = std::min(n, s + chunk);
      parts.push_back(net.forward(all_images.slice(0, s, e), all_joints.slice(0, s, e), rounded));
    }
    return torch::cat(parts, 0);
  };
  const torch::Tensor target = over_set(false);
  auto mean_squared_gap = [&]() { return (over_set(true) - target).pow(2).mean().item<double>(); };

  QuantisationAwareTuningReport r;
  r.initial_mean_squared_gap = mean_squared_gap();
  r.final_mean_squared_gap = r.initial_mean_squared_gap;
  CnnFloatWeights best = deployable;  // the weights of the smallest gap checked so far
  std::vector<TuningCheckpoint> checked;
  if (checkpoints != nullptr) checked.push_back({0, r.initial_mean_squared_gap, deployable});
  const std::vector<torch::Tensor> params = net.parameters();
  torch::optim::Adam optimiser(params, torch::optim::AdamOptions(config.learning_rate));
  const int64_t batch = std::min<int64_t>(n, static_cast<int64_t>(std::max<size_t>(config.batch_size, 1)));
  const size_t check_every = std::max<size_t>(config.check_every, 1);
  std::mt19937_64 rng(config.seed);
  std::vector<int64_t> order(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
  size_t cursor = order.size();
  for (size_t step = 1; step <= config.steps; ++step) {
    if (cursor + static_cast<size_t>(batch) > order.size()) {
      std::shuffle(order.begin(), order.end(), rng);
      cursor = 0;
    }
    const torch::Tensor index =
        torch::tensor(std::vector<int64_t>(order.begin() + static_cast<std::ptrdiff_t>(cursor),
                                           order.begin() + static_cast<std::ptrdiff_t>(cursor) + batch),
                      torch::kInt64);
    cursor += static_cast<size_t>(batch);
    // Half-cosine step size from learning_rate to 0: the last steps settle instead of hopping
    // weights across rounding boundaries.
    const double lr = 0.5 * config.learning_rate *
                      (1.0 + std::cos(M_PI * static_cast<double>(step - 1) / static_cast<double>(config.steps)));
    for (torch::optim::OptimizerParamGroup& group : optimiser.param_groups()) group.options().set_lr(lr);
    {
      torch::AutoGradMode grad_on(true);
      const torch::Tensor u = net.forward(all_images.index_select(0, index), all_joints.index_select(0, index), true);
      const torch::Tensor loss = (u - target.index_select(0, index)).pow(2).mean();
      if (!std::isfinite(loss.item<double>())) {
        *error = "quantisation-aware tuning: the loss is not finite at step " + std::to_string(step);
        return TuningStatus::kNonFiniteLoss;
      }
      optimiser.zero_grad();
      loss.backward();
      net.fc2_w.mutable_grad().mul_(net.fc2_column_mask);
      optimiser.step();
    }
    ++r.steps;
    if (step % check_every == 0 || step == config.steps) {
      const double gap = mean_squared_gap();
      if (!std::isfinite(gap)) {
        *error = "quantisation-aware tuning: the actions are not finite at step " + std::to_string(step);
        return TuningStatus::kNonFiniteLoss;
      }
      if (checkpoints != nullptr) checked.push_back({step, gap, net.weights(deployable)});
      if (gap < r.final_mean_squared_gap) {
        r.final_mean_squared_gap = gap;
        r.best_step = step;
        best = checkpoints != nullptr ? checked.back().weights : net.weights(deployable);
      }
    }
  }
  *tuned = std::move(best);
  if (checkpoints != nullptr) *checkpoints = std::move(checked);
  if (report != nullptr) *report = r;
  return TuningStatus::kOk;
}

std::vector<float> rounded_network_actions(const CnnFloatWeights& weights, const CnnInt8Model& model,
                                           const ObservationNormalisation& normalisation, const uint8_t* images,
                                           const float* joint_info, size_t count) {
  torch::NoGradGuard no_grad;
  const CnnArchitecture& a = weights.architecture;
  const RoundedNetwork net(weights, model, normalisation);
  const int64_t n = static_cast<int64_t>(count);
  const torch::Tensor u = net.forward(
      torch::from_blob(const_cast<uint8_t*>(images), {n, a.image_height, a.image_width, a.image_channels},
                       torch::kUInt8),
      torch::from_blob(const_cast<float*>(joint_info), {n, static_cast<int64_t>(a.joint_dim)}, torch::kFloat32),
      true);
  return values_of(u);
}

}  // namespace gpsplace::cnn
