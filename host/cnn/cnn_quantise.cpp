// Post-training quantisation of the CNN policy (cnn_quantise.hpp).
#include "cnn/cnn_quantise.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cnn/cnn_float_reference.hpp"

namespace gpsplace::cnn {
namespace {

struct Range {
  float lo = std::numeric_limits<float>::infinity();
  float hi = -std::numeric_limits<float>::infinity();
  void add(const std::vector<float>& v) {
    for (float x : v) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  void add(const Range& r) {
    lo = std::min(lo, r.lo);
    hi = std::max(hi, r.hi);
  }
};

// Multipliers must stay below 1 after float rounding of the stored scales: keep this margin.
constexpr double kMultiplierMargin = 1.0001;

// Per-output-channel symmetric weights: s_w[c] = max|w_c| / 127 (0 for an all-zero row, fixed
// up by finish_layer once the output scale is known).
Int8Layer quantise_weights(const std::vector<float>& w, size_t n_out) {
  Int8Layer layer;
  const size_t row = w.size() / n_out;
  layer.weight.resize(w.size());
  layer.weight_scale.resize(n_out);
  for (size_t o = 0; o < n_out; ++o) {
    float max_abs = 0.0f;
    for (size_t k = 0; k < row; ++k) max_abs = std::max(max_abs, std::fabs(w[o * row + k]));
    const float s = max_abs / 127.0f;
    layer.weight_scale[o] = s;
    for (size_t k = 0; k < row; ++k) {
      const double q = s > 0.0f ? std::round(static_cast<double>(w[o * row + k]) / s) : 0.0;
      layer.weight[o * row + k] = static_cast<int8_t>(std::clamp(q, -127.0, 127.0));
    }
  }
  return layer;
}

float max_weight_scale(const Int8Layer& layer) {
  return *std::max_element(layer.weight_scale.begin(), layer.weight_scale.end());
}

// Biases at scale s_in * s_w[c] and, when s_out > 0, the requantisation multipliers. Weight
// decay can all but zero a channel's weights: at s_w = max|w_c| / 127 its bias may then not fit
// int32, or its multiplier s_in s_w / s_out fall below what quantise_multiplier represents. Such
// a channel's scale is raised to the smallest that avoids both — |b_c| / (s_in 2^30) and
// 2^-31 s_out / s_in — and its weights (`w`, float, row-major) re-rounded at it: they are then
// mostly 0, which is what they nearly are.
// `s_out_channel` (optional, n_out entries): an output scale per channel instead of s_out.
bool finish_layer(Int8Layer* layer, const std::vector<float>& w, const std::vector<float>& bias, float s_in,
                  float s_out_tensor, const char* name, std::string* error, const float* s_out_channel = nullptr) {
  const size_t n_out = bias.size();
  const size_t row = w.size() / n_out;
  layer->bias.resize(n_out);
  for (size_t o = 0; o < n_out; ++o) {
    const float s_out = s_out_channel != nullptr ? s_out_channel[o] : s_out_tensor;
    float& s_w = layer->weight_scale[o];
    if (s_w == 0.0f) {
      s_w = s_out > 0.0f ? std::min(1.0f / 127.0f, 0.5f * s_out / s_in) : 1.0f / 127.0f;
    }
    const double bias_limit = 1073741824.0;  // 2^30: half of int32, room for the accumulation
    double floor = std::fabs(static_cast<double>(bias[o])) / (static_cast<double>(s_in) * bias_limit);
    if (s_out > 0.0f) floor = std::max(floor, std::ldexp(static_cast<double>(s_out), -31) / s_in);
    if (std::isfinite(floor) && static_cast<double>(s_w) < floor) {
      s_w = static_cast<float>(floor);
      for (size_t k = 0; k < row; ++k) {
        const double q = std::round(static_cast<double>(w[o * row + k]) / s_w);
        layer->weight[o * row + k] = static_cast<int8_t>(std::clamp(q, -127.0, 127.0));
      }
    }
    const double b = std::round(static_cast<double>(bias[o]) /
                                (static_cast<double>(s_in) * static_cast<double>(s_w)));
    if (!(std::fabs(b) < 2147483647.0)) {
      *error = std::string(name) + ": bias does not fit int32 at scale s_in*s_w";
      return false;
    }
    layer->bias[o] = static_cast<int32_t>(b);
  }
  if (s_out_tensor <= 0.0f) return true;
  layer->multiplier.resize(n_out);
  layer->shift.resize(n_out);
  for (size_t o = 0; o < n_out; ++o) {
    const float s_out = s_out_channel != nullptr ? s_out_channel[o] : s_out_tensor;
    const double m = static_cast<double>(s_in) * layer->weight_scale[o] / s_out;
    if (!quantise_multiplier(m, &layer->multiplier[o], &layer->shift[o])) {
      *error = std::string(name) + ": requantisation multiplier out of (2^-32, 1)";
      return false;
    }
  }
  return true;
}

}  // namespace

TensorQuantisation tensor_quantisation_from_range(float lo, float hi, float min_scale) {
  lo = std::min(lo, 0.0f);
  hi = std::max(hi, 0.0f);
  double scale = (static_cast<double>(hi) - lo) / 255.0;
  if (scale < min_scale) scale = min_scale;
  if (!(scale > 0.0)) scale = 1.0 / 255.0;  // an all-zero tensor
  TensorQuantisation q;
  q.scale = static_cast<float>(scale);
  const double z = std::round(-128.0 - lo / static_cast<double>(q.scale));
  q.zero_point = static_cast<int32_t>(std::clamp(z, -128.0, 127.0));
  return q;
}

TensorQuantisation tensor_quantisation_symmetric16(float lo, float hi, float min_scale) {
  const double magnitude = std::max(std::fabs(static_cast<double>(lo)), std::fabs(static_cast<double>(hi)));
  double scale = magnitude / 32767.0;
  if (scale < min_scale) scale = min_scale;
  if (!(scale > 0.0)) scale = 1.0 / 32767.0;  // an all-zero tensor
  TensorQuantisation q;
  q.scale = static_cast<float>(scale);
  q.zero_point = 0;
  return q;
}

bool quantise_multiplier(double m, int32_t* multiplier, int32_t* shift) {
  if (!(m > 0.0 && m < 1.0)) return false;
  int exponent = 0;
  const double fraction = std::frexp(m, &exponent);  // m = fraction * 2^exponent, [0.5, 1)
  int64_t q = std::llround(fraction * 2147483648.0);
  if (q == (int64_t{1} << 31)) {
    q >>= 1;
    ++exponent;
  }
  if (exponent > 0 || exponent < kCnnMinShift) return false;
  *multiplier = static_cast<int32_t>(q);
  *shift = exponent;
  return true;
}

void central_range(std::vector<float>& values, double coverage, float* lo, float* hi) {
  *lo = std::numeric_limits<float>::infinity();
  *hi = -std::numeric_limits<float>::infinity();
  if (values.empty()) return;
  const size_t last = values.size() - 1;
  const double tail = 0.5 * (1.0 - std::min(1.0, std::max(0.0, coverage)));
  // (the epsilon keeps tail * last = 5 from rounding down to 4.999... and then to 4)
  const size_t lo_rank = static_cast<size_t>(std::floor(tail * static_cast<double>(last) + 1e-9));
  const size_t hi_rank = last - lo_rank;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(lo_rank), values.end());
  *lo = values[lo_rank];
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(hi_rank), values.end());
  *hi = values[hi_rank];
}

bool quantise_cnn(const CnnFloatWeights& weights, const ObservationNormalisation& normalisation,
                  const uint8_t* images, const float* joint_info, size_t count,
                  CnnInt8Model* out, std::string* error, const QuantisationOptions& options) {
  if (count == 0) {
    *error = "calibration set is empty";
    return false;
  }
  if (!(options.joint_range_coverage > 0.0 && options.joint_range_coverage <= 1.0)) {
    *error = "joint_range_coverage must be in (0, 1], got " + std::to_string(options.joint_range_coverage);
    return false;
  }
  const CnnArchitecture& a = weights.architecture;
  if (options.head_bits != 8 && options.head_bits != 16) {
    *error = "head_bits must be 8 or 16, got " + std::to_string(options.head_bits);
    return false;
  }
  const bool head16 = options.head_bits == 16;
  if (head16 && a.fc1_outputs == 0 && !a.soft_argmax) {
    *error = "a 16-bit head needs FC1 or soft-argmax features: without FC1 the flattened int8 map "
             "would be the int16 concat";
    return false;
  }
  if (head16 && options.fc2_channel_scales) {
    *error = "fc2 per-channel output scales are for the 8-bit head, not with head_bits 16";
    return false;
  }
  // The head's tensors: int8 asymmetric, or int16 symmetric.
  auto head_tensor = [head16](float lo, float hi, float min_scale) {
    return head16 ? tensor_quantisation_symmetric16(lo, hi, min_scale)
                  : tensor_quantisation_from_range(lo, hi, min_scale);
  };
  if (a.linear_skip) {
    *error = "the network has a linear skip: quantise its deployable_weights (linear_skip_fold.hpp)";
    return false;
  }
  if (a.target_outputs > 0) {
    *error = "the network has a target estimate: quantise its deployable_weights (target_estimate_fold.hpp)";
    return false;
  }
  Range input, conv1, conv2, points, fc1, joints, fc2;
  std::vector<float> fc2_channel_max(a.fc2_outputs, 0.0f);  // per FC2 output, after ReLU
  std::vector<float> joint_values;
  joint_values.reserve(count * a.joint_dim);
  for (size_t s = 0; s < count; ++s) {
    const CnnFloatActivations act = cnn_float_reference(
        weights, normalisation, images + s * a.image_bytes(), joint_info + s * a.joint_dim);
    input.add(act.input);
    conv1.add(act.conv1);
    conv2.add(act.conv2);
    points.add(act.feature_points);
    fc1.add(act.fc1);
    joint_values.insert(joint_values.end(), act.joints.begin(), act.joints.end());
    fc2.add(act.fc2);
    for (size_t c = 0; c < act.fc2.size() && c < fc2_channel_max.size(); ++c) {
      fc2_channel_max[c] = std::max(fc2_channel_max[c], act.fc2[c]);
    }
  }
  central_range(joint_values, options.joint_range_coverage, &joints.lo, &joints.hi);

  CnnInt8Model m;
  m.architecture = a;
  TensorQuantisation* t = m.tensors;
  // QuantisationOptions::activation_grids: a given tensor's parameters where its scale keeps the
  // requantisation multipliers below 1, else the calibrated ones.
  const auto grid = [&options](CnnQuantTensor k, const TensorQuantisation& calibrated, float min_scale) {
    const TensorQuantisation* given = options.activation_grids;
    return given != nullptr && given[k].scale >= min_scale && given[k].scale > 0.0f ? given[k] : calibrated;
  };
  t[kCnnQuantInput] = grid(kCnnQuantInput, tensor_quantisation_from_range(input.lo, input.hi, 0.0f), 0.0f);

  m.conv1 = quantise_weights(weights.conv1_weight, a.conv1_channels);
  const float s_in = t[kCnnQuantInput].scale;
  const float conv1_min_scale = static_cast<float>(s_in * max_weight_scale(m.conv1) * kMultiplierMargin);
  t[kCnnQuantConv1Out] =
      grid(kCnnQuantConv1Out, tensor_quantisation_from_range(conv1.lo, conv1.hi, conv1_min_scale), conv1_min_scale);
  if (!finish_layer(&m.conv1, weights.conv1_weight, weights.conv1_bias, s_in, t[kCnnQuantConv1Out].scale, "conv1",
                    error)) {
    return false;
  }

  m.conv2 = quantise_weights(weights.conv2_weight, a.conv2_channels);
  const float s_c1 = t[kCnnQuantConv1Out].scale;
  const float conv2_min_scale =
      static_cast<float>(s_c1 * max_weight_scale(m.conv2) * kMultiplierMargin);
  // The image features' tensor: conv2's output, or the feature points. Without FC1 it is the
  // concat (FC2's input), whose range then covers the normalised joint info too.
  Range features = a.soft_argmax ? points : conv2;
  if (a.fc1_outputs == 0) features.add(joints);
  // (without FC1 they are the head's first tensor, int16 with a 16-bit head)
  const float features_min_scale = a.soft_argmax ? 0.0f : conv2_min_scale;
  const TensorQuantisation features_q =
      grid(a.fc1_outputs == 0 ? kCnnQuantConcat : a.soft_argmax ? kCnnQuantFeaturePoints : kCnnQuantConv2Out,
           a.fc1_outputs == 0 ? head_tensor(features.lo, features.hi, features_min_scale)
                              : tensor_quantisation_from_range(features.lo, features.hi, features_min_scale),
           features_min_scale);
  if (a.fc1_outputs == 0) t[kCnnQuantConcat] = features_q;
  if (a.soft_argmax) {
    t[kCnnQuantConv2Out] =
        grid(kCnnQuantConv2Out, tensor_quantisation_from_range(conv2.lo, conv2.hi, conv2_min_scale), conv2_min_scale);
    t[kCnnQuantFeaturePoints] = features_q;
    // e[d] = round(2^24 exp(-beta s d)): the softmax weight of a pixel d quantisation steps below
    // its channel's peak.
    const double step = static_cast<double>(weights.softmax_gain.at(0)) * t[kCnnQuantConv2Out].scale;
    m.soft_argmax_table.resize(kCnnSoftArgmaxTableSize);
    for (uint32_t d = 0; d < kCnnSoftArgmaxTableSize; ++d) {
      m.soft_argmax_table[d] = static_cast<uint32_t>(std::llround(kCnnSoftArgmaxTableOne * std::exp(-step * d)));
    }
  } else {
    t[kCnnQuantConv2Out] = features_q;
  }
  if (!finish_layer(&m.conv2, weights.conv2_weight, weights.conv2_bias, s_c1, t[kCnnQuantConv2Out].scale, "conv2",
                    error)) {
    return false;
  }

  if (a.fc1_outputs > 0) {
    m.fc1 = quantise_weights(weights.fc1_weight, a.fc1_outputs);
    const float s_c2 = t[a.soft_argmax ? kCnnQuantFeaturePoints : kCnnQuantConv2Out].scale;
    Range concat = fc1;
    concat.add(joints);
    const float concat_min_scale = static_cast<float>(s_c2 * max_weight_scale(m.fc1) * kMultiplierMargin);
    t[kCnnQuantConcat] = grid(kCnnQuantConcat, head_tensor(concat.lo, concat.hi, concat_min_scale), concat_min_scale);
    if (!finish_layer(&m.fc1, weights.fc1_weight, weights.fc1_bias, s_c2, t[kCnnQuantConcat].scale, "fc1", error)) {
      return false;
    }
  }

  m.fc2 = quantise_weights(weights.fc2_weight, a.fc2_outputs);
  const float s_cat = t[kCnnQuantConcat].scale;
  const float fc2_min_scale = static_cast<float>(s_cat * max_weight_scale(m.fc2) * kMultiplierMargin);
  t[kCnnQuantFc2Out] = grid(kCnnQuantFc2Out, head_tensor(fc2.lo, fc2.hi, fc2_min_scale), fc2_min_scale);
  const float s_f2 = t[kCnnQuantFc2Out].scale;
  // Per-channel FC2 output scales s_k (QuantisationOptions::fc2_channel_scales): FC2's
  // per-channel multipliers requantise channel k at s_k, every channel's zero point stays
  // -128 (ReLU: real 0 at the bottom of the range), and FC3 reads q_k at the tensor's scale s_f2
  // with s_k / s_f2 folded into its column k: sum_k w_ck s_k (q_k - z) = s_f2 sum_k w'_ck (q_k - z).
  std::vector<float> fc3_weight = weights.fc3_weight;
  if (options.fc2_channel_scales) {
    if (t[kCnnQuantFc2Out].zero_point != -128) {
      *error = "fc2: per-channel output scales need a ReLU output range starting at 0";
      return false;
    }
    // No channel finer than 1/256 of the tensor's step: a unit that weight decay has all but
    // switched off (range ~0, weights ~1e-9) would otherwise get a scale so small that the
    // bias floor of finish_layer pushes its multiplier above 1; 8 bits below the tensor's step
    // is more resolution than any unit's share of FC3 needs.
    const float finest = s_f2 / 256.0f;
    m.fc2_channel_scale.resize(a.fc2_outputs);
    for (size_t c = 0; c < a.fc2_outputs; ++c) {
      m.fc2_channel_scale[c] = std::max(
          finest, tensor_quantisation_from_range(0.0f, fc2_channel_max[c],
                                                 static_cast<float>(s_cat * m.fc2.weight_scale[c] * kMultiplierMargin))
                      .scale);
    }
    for (size_t o = 0; o < a.action_dim; ++o) {
      for (size_t c = 0; c < a.fc2_outputs; ++c) fc3_weight[o * a.fc2_outputs + c] *= m.fc2_channel_scale[c] / s_f2;
    }
  }
  if (!finish_layer(&m.fc2, weights.fc2_weight, weights.fc2_bias, s_cat, s_f2, "fc2", error,
                    m.fc2_channel_scale.empty() ? nullptr : m.fc2_channel_scale.data())) {
    return false;
  }

  m.fc3 = quantise_weights(fc3_weight, a.action_dim);
  if (!finish_layer(&m.fc3, fc3_weight, weights.fc3_bias, s_f2, 0.0f, "fc3", error)) return false;
  m.fc3.output_scale.resize(a.action_dim);
  for (size_t o = 0; o < a.action_dim; ++o) {
    m.fc3.output_scale[o] = static_cast<float>(static_cast<double>(s_f2) * m.fc3.weight_scale[o]);
  }
  // The runtime's int32 accumulators: |bias| + max|x| sum|w| must fit (the section validator's
  // bound), |x| <= 32768 in the 16-bit head, <= 128 (after the zero point is folded) otherwise.
  if (head16) {
    for (const auto& [layer, name] : {std::pair<const Int8Layer*, const char*>{&m.fc2, "fc2"}, {&m.fc3, "fc3"}}) {
      const size_t n_out = layer->bias.size(), row = layer->weight.size() / n_out;
      for (size_t o = 0; o < n_out; ++o) {
        int64_t bound = std::abs(int64_t{layer->bias[o]});
        for (size_t k = 0; k < row; ++k) bound += 32768 * std::abs(int64_t{layer->weight[o * row + k]});
        if (bound > INT32_MAX) {
          *error = std::string(name) + ": the worst-case accumulator exceeds int32 with 16-bit inputs";
          return false;
        }
      }
    }
  }
  m.head_bits = options.head_bits;
  *out = std::move(m);
  return true;
}

}  // namespace gpsplace::cnn
