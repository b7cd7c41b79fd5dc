#include "cnn/cnn_weight_average.hpp"

#include <cstddef>

namespace gpsplace::cnn {

namespace {

bool same_architecture(const CnnArchitecture& a, const CnnArchitecture& b) {
  return a.image_height == b.image_height && a.image_width == b.image_width &&
         a.image_channels == b.image_channels && a.conv1_channels == b.conv1_channels &&
         a.conv2_channels == b.conv2_channels && a.pool_after_conv2 == b.pool_after_conv2 &&
         a.fc1_outputs == b.fc1_outputs && a.joint_dim == b.joint_dim && a.fc2_outputs == b.fc2_outputs &&
         a.action_dim == b.action_dim && a.soft_argmax == b.soft_argmax && a.linear_skip == b.linear_skip &&
         a.target_outputs == b.target_outputs && a.image_to_fc2 == b.image_to_fc2;
}

// Every array of the weights with its name, in one place so that none is forgotten.
template <typename Weights, typename Visit>
void for_each_array(Weights& w, Visit&& visit) {
  visit("conv1_weight", w.conv1_weight);
  visit("conv1_bias", w.conv1_bias);
  visit("conv2_weight", w.conv2_weight);
  visit("conv2_bias", w.conv2_bias);
  visit("softmax_gain", w.softmax_gain);
  visit("fc1_weight", w.fc1_weight);
  visit("fc1_bias", w.fc1_bias);
  visit("fc2_weight", w.fc2_weight);
  visit("fc2_bias", w.fc2_bias);
  visit("fc3_weight", w.fc3_weight);
  visit("fc3_bias", w.fc3_bias);
  visit("skip_weight", w.skip_weight);
  visit("target_weight", w.target_weight);
  visit("target_bias", w.target_bias);
  visit("target_points_map", w.target_points_map);
  visit("target_points_offset", w.target_points_offset);
  visit("relative_input", w.relative_input);
}

}  // namespace

bool average_cnn_weights(const std::vector<CnnFloatWeights>& networks, CnnFloatWeights* out, std::string* error) {
  if (networks.empty()) {
    *error = "no networks to average";
    return false;
  }
  const CnnFloatWeights& first = networks.front();
  // Every visit walks the arrays in the same order: they pair up by position.
  std::vector<size_t> sizes;
  for_each_array(first, [&](const char*, const std::vector<float>& a) { sizes.push_back(a.size()); });
  for (size_t n = 1; n < networks.size(); ++n) {
    if (!same_architecture(first.architecture, networks[n].architecture)) {
      *error = "network " + std::to_string(n) + ": architecture differs from network 0's";
      return false;
    }
    std::string mismatch;
    size_t i = 0;
    for_each_array(networks[n], [&](const char* name, const std::vector<float>& a) {
      if (mismatch.empty() && a.size() != sizes[i]) mismatch = name;
      ++i;
    });
    if (!mismatch.empty()) {
      *error = "network " + std::to_string(n) + ": " + mismatch + " differs in size from network 0's";
      return false;
    }
  }
  // Accumulated in double: the mean of K float32 values, rounded once.
  CnnFloatWeights mean = first;
  std::vector<std::vector<double>> sums;
  for_each_array(mean, [&](const char*, std::vector<float>& a) { sums.emplace_back(a.size(), 0.0); });
  for (const CnnFloatWeights& w : networks) {
    size_t k = 0;
    for_each_array(w, [&](const char*, const std::vector<float>& a) {
      for (size_t j = 0; j < a.size(); ++j) sums[k][j] += a[j];
      ++k;
    });
  }
  const double count = static_cast<double>(networks.size());
  size_t k = 0;
  for_each_array(mean, [&](const char*, std::vector<float>& a) {
    for (size_t j = 0; j < a.size(); ++j) a[j] = static_cast<float>(sums[k][j] / count);
    ++k;
  });
  *out = std::move(mean);
  return true;
}

}  // namespace gpsplace::cnn
