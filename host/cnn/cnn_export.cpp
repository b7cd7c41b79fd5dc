// CNN section packing (cnn_export.hpp).
#include "cnn/cnn_export.hpp"

#include <cstring>
#include <string>

namespace gpsplace::cnn {
namespace {

// Appends little-endian words and 16-byte-aligned arrays (zero padding) to a payload.
class PayloadWriter {
 public:
  void u32(uint32_t v) {
    for (int b = 0; b < 4; ++b) bytes_.push_back(static_cast<uint8_t>(v >> (8 * b)));
  }
  template <typename T>
  void array(const std::vector<T>& values) {
    const size_t start = bytes_.size();
    bytes_.resize(start + values.size() * sizeof(T));
    if (!values.empty()) std::memcpy(bytes_.data() + start, values.data(), values.size() * sizeof(T));
    pad();
  }
  void pad() {
    while (bytes_.size() % kCnnArrayAlignment != 0) bytes_.push_back(0);
  }
  std::vector<uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<uint8_t> bytes_;
};

void write_header(PayloadWriter* w, uint32_t format, const CnnArchitecture& a) {
  w->u32(format);
  w->u32(a.image_height);
  w->u32(a.image_width);
  w->u32(a.image_channels);
  w->u32(a.conv1_channels);
  w->u32(a.conv2_channels);
  w->u32(a.pool_after_conv2 ? 1u : 0u);
  w->u32(a.fc1_outputs);
  w->u32(a.joint_dim);
  w->u32(a.fc2_outputs);
  w->u32(a.action_dim);
  w->u32(a.soft_argmax ? kCnnFeaturesSoftArgmax : kCnnFeaturesFlatten);
}

// Index in the runtime's input order of PyTorch FC input i: feature columns move to HWC order
// when they come straight from the flattened conv features; other columns (feature points,
// FC1 outputs, joints) stay.
uint32_t fc_input_index(const CnnArchitecture& a, bool features_in, uint32_t i) {
  if (features_in && !a.soft_argmax && i < a.flat_features()) return hwc_feature_index(a, i);
  return i;
}

// OIHW -> HWIO (float conv).
template <typename T>
std::vector<T> conv_oihw_to_hwio(const std::vector<T>& w, uint32_t cin, uint32_t cout) {
  std::vector<T> out(w.size());
  for (uint32_t o = 0; o < cout; ++o)
    for (uint32_t i = 0; i < cin; ++i)
      for (uint32_t k = 0; k < 9; ++k) out[(k * cin + i) * cout + o] = w[(o * cin + i) * 9 + k];
  return out;
}

// OIHW -> OHWI (int8 conv).
template <typename T>
std::vector<T> conv_oihw_to_ohwi(const std::vector<T>& w, uint32_t cin, uint32_t cout) {
  std::vector<T> out(w.size());
  for (uint32_t o = 0; o < cout; ++o)
    for (uint32_t i = 0; i < cin; ++i)
      for (uint32_t k = 0; k < 9; ++k) out[(o * 9 + k) * cin + i] = w[(o * cin + i) * 9 + k];
  return out;
}

// PyTorch [out][in] -> input-major [in'][out] with input columns permuted (float FC).
std::vector<float> fc_to_input_major(const CnnArchitecture& a, const std::vector<float>& w,
                                     uint32_t n_out, bool features_in) {
  const uint32_t n_in = static_cast<uint32_t>(w.size() / n_out);
  std::vector<float> out(w.size());
  for (uint32_t o = 0; o < n_out; ++o)
    for (uint32_t i = 0; i < n_in; ++i)
      out[static_cast<size_t>(fc_input_index(a, features_in, i)) * n_out + o] =
          w[static_cast<size_t>(o) * n_in + i];
  return out;
}

// PyTorch [out][in] -> output-major [out][in'] with input columns permuted (int8 FC).
std::vector<int8_t> fc_permute_inputs(const CnnArchitecture& a, const std::vector<int8_t>& w,
                                      uint32_t n_out, bool features_in) {
  const uint32_t n_in = static_cast<uint32_t>(w.size() / n_out);
  std::vector<int8_t> out(w.size());
  for (uint32_t o = 0; o < n_out; ++o)
    for (uint32_t i = 0; i < n_in; ++i)
      out[static_cast<size_t>(o) * n_in + fc_input_index(a, features_in, i)] =
          w[static_cast<size_t>(o) * n_in + i];
  return out;
}

// bias - z_in * sum_i w[o][i]: the FC kernels then accumulate bias + sum w*x.
bool fold_zero_point(const Int8Layer& layer, int32_t z_in, std::vector<int32_t>* out) {
  const size_t n_out = layer.bias.size(), n_in = layer.weight.size() / n_out;
  out->resize(n_out);
  for (size_t o = 0; o < n_out; ++o) {
    int64_t sum = 0;
    for (size_t i = 0; i < n_in; ++i) sum += layer.weight[o * n_in + i];
    const int64_t folded = int64_t{layer.bias[o]} - int64_t{z_in} * sum;
    if (folded < INT32_MIN || folded > INT32_MAX) return false;
    (*out)[o] = static_cast<int32_t>(folded);
  }
  return true;
}

}  // namespace

uint32_t hwc_feature_index(const CnnArchitecture& a, uint32_t torch_index) {
  const uint32_t hf = cnn_feature_height(a.dims()), wf = cnn_feature_width(a.dims());
  const uint32_t c = torch_index / (hf * wf);
  const uint32_t yx = torch_index % (hf * wf);
  return yx * a.conv2_channels + c;
}

std::vector<uint8_t> export_cnn_section_float32(const CnnFloatWeights& w) {
  const CnnArchitecture& a = w.architecture;
  const CnnDims d = a.dims();
  const bool fc1 = a.fc1_outputs > 0;
  if (a.linear_skip) return {};  // not a runtime layer: export deployable_weights (linear_skip_fold.hpp)
  if (a.target_outputs > 0) return {};  // likewise (target_estimate_fold.hpp)
  if (w.conv1_weight.size() != cnn_conv1_weight_count(d) || w.conv1_bias.size() != a.conv1_channels ||
      w.conv2_weight.size() != cnn_conv2_weight_count(d) || w.conv2_bias.size() != a.conv2_channels ||
      w.softmax_gain.size() != (a.soft_argmax ? 1u : 0u) ||
      w.fc1_weight.size() != cnn_fc1_weight_count(d) || w.fc1_bias.size() != a.fc1_outputs ||
      w.fc2_weight.size() != cnn_fc2_weight_count(d) || w.fc2_bias.size() != a.fc2_outputs ||
      w.fc3_weight.size() != cnn_fc3_weight_count(d) || w.fc3_bias.size() != a.action_dim) {
    return {};
  }
  PayloadWriter out;
  write_header(&out, kCnnFormatFloat32, a);
  out.array(conv_oihw_to_hwio(w.conv1_weight, a.image_channels, a.conv1_channels));
  out.array(w.conv1_bias);
  out.array(conv_oihw_to_hwio(w.conv2_weight, a.conv1_channels, a.conv2_channels));
  out.array(w.conv2_bias);
  if (a.soft_argmax) out.array(w.softmax_gain);
  if (fc1) {
    out.array(fc_to_input_major(a, w.fc1_weight, a.fc1_outputs, true));
    out.array(w.fc1_bias);
  }
  out.array(fc_to_input_major(a, w.fc2_weight, a.fc2_outputs, !fc1));
  out.array(w.fc2_bias);
  out.array(fc_to_input_major(a, w.fc3_weight, a.action_dim, false));
  out.array(w.fc3_bias);
  return out.take();
}

std::vector<uint8_t> export_cnn_section_int8(const CnnInt8Model& m, std::string* error) {
  const CnnArchitecture& a = m.architecture;
  const bool fc1 = a.fc1_outputs > 0;
  if (m.head_bits != 8 && m.head_bits != 16) {
    *error = "head_bits is " + std::to_string(m.head_bits) + ", expected 8 or 16";
    return {};
  }
  PayloadWriter out;
  write_header(&out, m.head_bits == 16 ? kCnnFormatInt8Head16 : kCnnFormatInt8, a);
  const uint32_t tensors = cnn_quant_tensor_count(a.dims());
  std::vector<uint8_t> table(tensors * kCnnQuantEntryBytes);
  for (uint32_t t = 0; t < tensors; ++t) {
    std::memcpy(&table[t * kCnnQuantEntryBytes], &m.tensors[t].scale, 4);
    std::memcpy(&table[t * kCnnQuantEntryBytes + 4], &m.tensors[t].zero_point, 4);
  }
  out.array(table);
  auto requantised = [&out](const Int8Layer& l, const std::vector<int8_t>& weights,
                            const std::vector<int32_t>& bias) {
    out.array(weights);
    out.array(bias);
    out.array(l.multiplier);
    out.array(l.shift);
  };
  requantised(m.conv1, conv_oihw_to_ohwi(m.conv1.weight, a.image_channels, a.conv1_channels),
              m.conv1.bias);
  requantised(m.conv2, conv_oihw_to_ohwi(m.conv2.weight, a.conv1_channels, a.conv2_channels),
              m.conv2.bias);
  if (a.soft_argmax) {
    if (m.soft_argmax_table.size() != kCnnSoftArgmaxTableSize) {
      *error = "soft-argmax exp table has " + std::to_string(m.soft_argmax_table.size()) + " entries, expected 256";
      return {};
    }
    out.array(m.soft_argmax_table);
  }
  std::vector<int32_t> folded;
  if (fc1) {
    const uint32_t fc1_input = a.soft_argmax ? kCnnQuantFeaturePoints : kCnnQuantConv2Out;
    if (!fold_zero_point(m.fc1, m.tensors[fc1_input].zero_point, &folded)) {
      *error = "fc1: folded bias does not fit int32";
      return {};
    }
    requantised(m.fc1, fc_permute_inputs(a, m.fc1.weight, a.fc1_outputs, true), folded);
  }
  if (!fold_zero_point(m.fc2, m.tensors[kCnnQuantConcat].zero_point, &folded)) {
    *error = "fc2: folded bias does not fit int32";
    return {};
  }
  requantised(m.fc2, fc_permute_inputs(a, m.fc2.weight, a.fc2_outputs, !fc1), folded);
  if (!fold_zero_point(m.fc3, m.tensors[kCnnQuantFc2Out].zero_point, &folded)) {
    *error = "fc3: folded bias does not fit int32";
    return {};
  }
  out.array(m.fc3.weight);
  out.array(folded);
  out.array(m.fc3.output_scale);
  return out.take();
}

std::vector<uint8_t> export_observation_normalisation_section(const ObservationNormalisation& n) {
  PayloadWriter out;
  out.u32(static_cast<uint32_t>(n.joint_mean.size()));
  out.u32(static_cast<uint32_t>(n.image_mean.size()));
  out.u32(n.phase_input ? 1u : 0u);
  out.u32(0);
  out.array(n.joint_mean);
  out.array(n.joint_std);
  out.array(n.image_mean);
  out.array(n.image_std);
  return out.take();
}

}  // namespace gpsplace::cnn
