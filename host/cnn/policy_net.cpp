// The libtorch CNN policy (policy_net.hpp, torch_policy_module.hpp).
#include "cnn/policy_net.hpp"

#include <cmath>
#include <cstring>

#include "cnn/torch_policy_module.hpp"

namespace gpsplace::cnn {

TorchPolicyModuleImpl::TorchPolicyModuleImpl(const CnnArchitecture& architecture)
    : arch(architecture) {
  using torch::nn::Conv2dOptions;
  conv1 = register_module(
      "conv1", torch::nn::Conv2d(Conv2dOptions(arch.image_channels, arch.conv1_channels, 3)
                                     .stride(1)
                                     .padding(1)));
  conv2 = register_module(
      "conv2", torch::nn::Conv2d(Conv2dOptions(arch.conv1_channels, arch.conv2_channels, 3)
                                     .stride(1)
                                     .padding(1)));
  if (arch.fc1_outputs > 0) {
    fc1 = register_module("fc1", torch::nn::Linear(arch.flat_features(), arch.fc1_outputs));
  }
  if (arch.soft_argmax) {
    const int64_t hf = cnn_feature_height(arch.dims()), wf = cnn_feature_width(arch.dims());
    log_softmax_gain = register_parameter("log_softmax_gain", torch::zeros({1}));  // beta = 1
    torch::Tensor xs, ys;
    soft_argmax_grids(hf, wf, &xs, &ys);
    grid_x = register_buffer("grid_x", xs);
    grid_y = register_buffer("grid_y", ys);
  }
  fc2 = register_module("fc2", torch::nn::Linear(arch.fc2_inputs(), arch.fc2_outputs));
  fc3 = register_module("fc3", torch::nn::Linear(arch.fc2_outputs, arch.action_dim));
  if (arch.linear_skip) {  // created last and zero: the network starts as the one without it
    skip = register_module(
        "skip", torch::nn::Linear(torch::nn::LinearOptions(arch.fc2_inputs(), arch.action_dim).bias(false)));
    torch::NoGradGuard no_grad;
    skip->weight.zero_();
  }
  const int64_t C = arch.image_channels, J = arch.joint_dim;
  if (arch.target_outputs > 0) {  // no relative input until the trainer sets the constants
    const int64_t L = arch.target_outputs;
    target_head = register_module("target_head", torch::nn::Linear(arch.image_feature_count(), L));
    target_points_map = register_buffer("target_points_map", torch::zeros({J, L}));
    target_points_offset = register_buffer("target_points_offset", torch::zeros({1, J}));
    relative_input = register_buffer("relative_input", torch::zeros({1, J}));
  }
  image_mean = register_buffer("image_mean", torch::zeros({1, C, 1, 1}));
  image_std = register_buffer("image_std", torch::ones({1, C, 1, 1}));
  joint_mean = register_buffer("joint_mean", torch::zeros({1, J}));
  joint_std = register_buffer("joint_std", torch::ones({1, J}));
  robot_input_mask = register_buffer("robot_input_mask", torch::ones({1, J}));
}

torch::Tensor TorchPolicyModuleImpl::image_features(const torch::Tensor& images_u8) {
  // [B, H, W, C] bytes -> [B, C, H, W] floats in [0, 1], normalised.
  torch::Tensor x = images_u8.permute({0, 3, 1, 2}).to(torch::kFloat32).div(255.0f);
  x = (x - image_mean) / image_std;
  x = torch::relu(conv1->forward(x));
  x = torch::max_pool2d(x, 2);
  x = torch::relu(conv2->forward(x));
  if (arch.pool_after_conv2) x = torch::max_pool2d(x, 2);
  if (arch.soft_argmax) {
    x = soft_argmax_points(x, log_softmax_gain.exp(), grid_x, grid_y);
  } else {
    x = x.flatten(1);  // channel-major (c, h, w)
  }
  if (arch.fc1_outputs > 0) x = torch::relu(fc1->forward(x));
  return x;
}

torch::Tensor TorchPolicyModuleImpl::fc2_input(const torch::Tensor& features, const torch::Tensor& joints) {
  torch::Tensor j = (joints - joint_mean) / joint_std;
  if (target_head) {
    // Relative inputs: (x_j − x*_j)/s_j = z_j − (x*_j − m_j)/s_j, x* = map p̂ + offset.
    const torch::Tensor target_points = target_head->forward(features).matmul(target_points_map.t()) + target_points_offset;
    j = j - relative_input * (target_points - joint_mean) / joint_std;
  }
  j = j * robot_input_mask;
  return arch.image_to_fc2 ? torch::cat({features, j}, 1) : j;
}

torch::Tensor TorchPolicyModuleImpl::forward(const torch::Tensor& images_u8,
                                             const torch::Tensor& joints) {
  return head(fc2_input(image_features(images_u8), joints));
}

torch::Tensor TorchPolicyModuleImpl::head(const torch::Tensor& x) {
  const torch::Tensor u = fc3->forward(torch::relu(fc2->forward(x)));
  return skip ? u + skip->forward(x) : u;
}

void TorchPolicyModuleImpl::set_normalisation(const ObservationNormalisation& n) {
  torch::NoGradGuard no_grad;
  const int64_t C = arch.image_channels, J = arch.joint_dim;
  image_mean.copy_(torch::tensor(n.image_mean).reshape({1, C, 1, 1}));
  image_std.copy_(torch::tensor(n.image_std).reshape({1, C, 1, 1}));
  joint_mean.copy_(torch::tensor(n.joint_mean).reshape({1, J}));
  joint_std.copy_(torch::tensor(n.joint_std).reshape({1, J}));
}

std::vector<torch::Tensor> TorchPolicyModuleImpl::regularised_weights() const {
  std::vector<torch::Tensor> w{conv1->weight, conv2->weight, fc2->weight, fc3->weight};
  if (fc1) w.push_back(fc1->weight);
  if (skip) w.push_back(skip->weight);
  return w;
}

void soft_argmax_grids(int64_t hf, int64_t wf, torch::Tensor* grid_x, torch::Tensor* grid_y) {
  const torch::Tensor xs = torch::arange(wf, torch::kFloat32) * 2 - static_cast<float>(wf - 1);
  const torch::Tensor ys = torch::arange(hf, torch::kFloat32) * 2 - static_cast<float>(hf - 1);
  *grid_x = xs.repeat({hf}).reshape({1, 1, hf * wf});
  *grid_y = ys.repeat_interleave(wf).reshape({1, 1, hf * wf});
}

torch::Tensor soft_argmax_points(const torch::Tensor& x, const torch::Tensor& gain, const torch::Tensor& grid_x,
                                 const torch::Tensor& grid_y) {
  const int64_t hf = x.size(2), wf = x.size(3);
  const torch::Tensor p = torch::softmax(x.flatten(2) * gain, 2);
  const torch::Tensor fx = (p * grid_x).sum(2) / static_cast<float>(wf - 1);
  const torch::Tensor fy = (p * grid_y).sum(2) / static_cast<float>(hf - 1);
  return torch::stack({fx, fy}, 2).flatten(1);
}

torch::Tensor image_tensor(const CnnArchitecture& arch, const uint8_t* images, size_t count) {
  return torch::from_blob(const_cast<uint8_t*>(images),
                          {static_cast<int64_t>(count), arch.image_height, arch.image_width,
                           arch.image_channels},
                          torch::kUInt8);
}

torch::Tensor joint_tensor(const CnnArchitecture& arch, const float* joint_info, size_t count) {
  return torch::from_blob(const_cast<float*>(joint_info),
                          {static_cast<int64_t>(count), arch.joint_dim}, torch::kFloat32);
}

namespace {

std::vector<float> to_vector(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous().to(torch::kFloat32);
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

bool copy_into(torch::Tensor& dst, const std::vector<float>& src) {
  if (static_cast<int64_t>(src.size()) != dst.numel()) return false;
  torch::NoGradGuard no_grad;
  dst.copy_(torch::from_blob(const_cast<float*>(src.data()), dst.sizes(), torch::kFloat32));
  return true;
}

}  // namespace

CnnPolicyNet::CnnPolicyNet(const CnnArchitecture& architecture, uint64_t seed) {
  at::set_num_threads(1);
  torch::manual_seed(seed);
  impl_ = std::make_unique<Impl>(architecture);
  impl_->normalisation = identity_normalisation(architecture);
}

CnnPolicyNet::~CnnPolicyNet() = default;
CnnPolicyNet::CnnPolicyNet(CnnPolicyNet&&) noexcept = default;
CnnPolicyNet& CnnPolicyNet::operator=(CnnPolicyNet&&) noexcept = default;

const CnnArchitecture& CnnPolicyNet::architecture() const { return impl_->module->arch; }

void CnnPolicyNet::set_normalisation(const ObservationNormalisation& normalisation) {
  impl_->normalisation = normalisation;
  impl_->module->set_normalisation(normalisation);
}

const ObservationNormalisation& CnnPolicyNet::normalisation() const {
  return impl_->normalisation;
}

bool CnnPolicyNet::set_unread_robot_inputs(const std::vector<bool>& unread) {
  TorchPolicyModuleImpl& m = *impl_->module;
  if (unread.size() != m.arch.joint_dim) return false;
  std::vector<float> mask(unread.size());
  for (size_t j = 0; j < unread.size(); ++j) mask[j] = unread[j] ? 0.0f : 1.0f;
  copy_into(m.robot_input_mask, mask);
  return true;
}

bool CnnPolicyNet::rescale_joint_normalisation(const std::vector<float>& joint_mean,
                                               const std::vector<float>& joint_std) {
  TorchPolicyModuleImpl& m = *impl_->module;
  const int64_t J = m.arch.joint_dim;
  ObservationNormalisation& n = impl_->normalisation;
  // With a target estimate the relative inputs' offsets depend on m: not a column rescaling.
  if (m.target_head) return false;
  if (static_cast<int64_t>(joint_mean.size()) != J || static_cast<int64_t>(joint_std.size()) != J) return false;
  for (int64_t k = 0; k < J; ++k) {
    if (!(joint_std[k] > 0.0f) || !std::isfinite(joint_std[k]) || !std::isfinite(joint_mean[k])) return false;
  }
  torch::NoGradGuard no_grad;
  const int64_t first = static_cast<int64_t>(m.arch.concat_inputs()) - J;  // joints follow the image features
  torch::Tensor W = m.fc2->weight.narrow(1, first, J);  // [fc2_outputs, J], a view
  const torch::Tensor old_mean = torch::tensor(n.joint_mean), old_std = torch::tensor(n.joint_std);
  const torch::Tensor new_mean = torch::tensor(joint_mean), new_std = torch::tensor(joint_std);
  m.fc2->bias.add_(W.matmul((new_mean - old_mean) / old_std));
  W.mul_((new_std / old_std).unsqueeze(0));
  if (m.skip) {  // S's joint columns likewise; S has no bias, so its shift goes to FC3's
    torch::Tensor S = m.skip->weight.narrow(1, first, J);
    m.fc3->bias.add_(S.matmul((new_mean - old_mean) / old_std));
    S.mul_((new_std / old_std).unsqueeze(0));
  }
  n.joint_mean = joint_mean;
  n.joint_std = joint_std;
  m.set_normalisation(n);
  return true;
}

CnnFloatWeights CnnPolicyNet::weights() const {
  const TorchPolicyModuleImpl& m = *impl_->module;
  CnnFloatWeights w;
  w.architecture = m.arch;
  w.conv1_weight = to_vector(m.conv1->weight);
  w.conv1_bias = to_vector(m.conv1->bias);
  w.conv2_weight = to_vector(m.conv2->weight);
  w.conv2_bias = to_vector(m.conv2->bias);
  if (m.log_softmax_gain.defined()) w.softmax_gain = to_vector(m.log_softmax_gain.exp());
  if (m.fc1) {
    w.fc1_weight = to_vector(m.fc1->weight);
    w.fc1_bias = to_vector(m.fc1->bias);
  }
  w.fc2_weight = to_vector(m.fc2->weight);
  w.fc2_bias = to_vector(m.fc2->bias);
  w.fc3_weight = to_vector(m.fc3->weight);
  w.fc3_bias = to_vector(m.fc3->bias);
  if (m.skip) w.skip_weight = to_vector(m.skip->weight);
  // An unread robot input's columns had no effect in training (the mask zeroed the input). Held
  // at zero, they let the deployed network, fed the raw input, compute the trained function.
  const std::vector<float> mask = to_vector(m.robot_input_mask);
  const size_t inputs = m.arch.fc2_inputs(), first_robot = inputs - m.arch.joint_dim;
  for (size_t j = 0; j < mask.size(); ++j) {
    if (mask[j] != 0.0f) continue;
    for (size_t row = 0; row < m.arch.fc2_outputs; ++row) w.fc2_weight[row * inputs + first_robot + j] = 0.0f;
    for (size_t row = 0; row < w.skip_weight.size() / inputs; ++row) w.skip_weight[row * inputs + first_robot + j] = 0.0f;
  }
  if (m.target_head) {
    w.target_weight = to_vector(m.target_head->weight);
    w.target_bias = to_vector(m.target_head->bias);
    w.target_points_map = to_vector(m.target_points_map);
    w.target_points_offset = to_vector(m.target_points_offset);
    w.relative_input = to_vector(m.relative_input);
  }
  return w;
}

bool CnnPolicyNet::set_weights(const CnnFloatWeights& w) {
  TorchPolicyModuleImpl& m = *impl_->module;
  const auto n = [](const torch::Tensor& t) { return static_cast<size_t>(t.numel()); };
  bool sizes_ok = w.conv1_weight.size() == n(m.conv1->weight) &&
                  w.conv1_bias.size() == n(m.conv1->bias) &&
                  w.conv2_weight.size() == n(m.conv2->weight) &&
                  w.conv2_bias.size() == n(m.conv2->bias) &&
                  w.fc2_weight.size() == n(m.fc2->weight) &&
                  w.fc2_bias.size() == n(m.fc2->bias) &&
                  w.fc3_weight.size() == n(m.fc3->weight) && w.fc3_bias.size() == n(m.fc3->bias);
  if (m.fc1) {
    sizes_ok = sizes_ok && w.fc1_weight.size() == n(m.fc1->weight) &&
               w.fc1_bias.size() == n(m.fc1->bias);
  } else {
    sizes_ok = sizes_ok && w.fc1_weight.empty() && w.fc1_bias.empty();
  }
  sizes_ok = sizes_ok && w.architecture.linear_skip == m.arch.linear_skip &&
             w.skip_weight.size() == (m.skip ? n(m.skip->weight) : 0u);
  if (m.target_head) {
    sizes_ok = sizes_ok && w.architecture.target_outputs == m.arch.target_outputs &&
               w.architecture.image_to_fc2 == m.arch.image_to_fc2 &&
               w.target_weight.size() == n(m.target_head->weight) && w.target_bias.size() == n(m.target_head->bias) &&
               w.target_points_map.size() == n(m.target_points_map) &&
               w.target_points_offset.size() == n(m.target_points_offset) &&
               w.relative_input.size() == n(m.relative_input);
    for (float r : w.relative_input) sizes_ok = sizes_ok && (r == 0.0f || r == 1.0f);
  } else {
    sizes_ok = sizes_ok && w.architecture.target_outputs == 0 && w.target_weight.empty() &&
               w.target_bias.empty() && w.target_points_map.empty() && w.target_points_offset.empty() &&
               w.relative_input.empty();
  }
  if (m.log_softmax_gain.defined()) {
    sizes_ok = sizes_ok && w.softmax_gain.size() == 1 && w.softmax_gain[0] > 0.0f &&
               std::isfinite(w.softmax_gain[0]);
  } else {
    sizes_ok = sizes_ok && w.softmax_gain.empty();
  }
  if (!sizes_ok) return false;
  copy_into(m.conv1->weight, w.conv1_weight);
  copy_into(m.conv1->bias, w.conv1_bias);
  copy_into(m.conv2->weight, w.conv2_weight);
  copy_into(m.conv2->bias, w.conv2_bias);
  if (m.log_softmax_gain.defined()) {
    torch::NoGradGuard no_grad;
    m.log_softmax_gain.fill_(std::log(w.softmax_gain[0]));
  }
  if (m.fc1) {
    copy_into(m.fc1->weight, w.fc1_weight);
    copy_into(m.fc1->bias, w.fc1_bias);
  }
  copy_into(m.fc2->weight, w.fc2_weight);
  copy_into(m.fc2->bias, w.fc2_bias);
  copy_into(m.fc3->weight, w.fc3_weight);
  copy_into(m.fc3->bias, w.fc3_bias);
  if (m.skip) copy_into(m.skip->weight, w.skip_weight);
  if (m.target_head) {
    copy_into(m.target_head->weight, w.target_weight);
    copy_into(m.target_head->bias, w.target_bias);
    copy_into(m.target_points_map, w.target_points_map);
    copy_into(m.target_points_offset, w.target_points_offset);
    copy_into(m.relative_input, w.relative_input);
  }
  return true;
}

std::vector<float> CnnPolicyNet::forward(const uint8_t* images, const float* joint_info,
                                         size_t count) const {
  torch::NoGradGuard no_grad;
  const CnnArchitecture& arch = architecture();
  const torch::Tensor out = impl_->module->forward(image_tensor(arch, images, count),
                                                   joint_tensor(arch, joint_info, count));
  return to_vector(out);
}

}  // namespace gpsplace::cnn
