#pragma once
// The post-training-quantised CNN policy on the host, in PyTorch's layouts (OIHW conv weights,
// [out][in] FC weights, FC1 columns in channel-major flatten order). Produced by quantise_cnn
// (cnn_quantise.hpp), executed by the integer reference (cnn_int8_reference.hpp) and packed
// into the runtime's int8 section layout by export_cnn_section_int8 (cnn_export.hpp).
//
// Scheme: activations asymmetric int8 per tensor, real = scale * (q - zero_point), range from
// calibration min/max widened to include 0; weights symmetric int8 per output channel,
// w = weight_scale[c] * q, q in [-127, 127]; biases int32 at scale s_in * weight_scale[c];
// requantisation by (multiplier, shift) with multiplier * 2^(shift - 31) = s_in s_w[c] / s_out
// (cnn_fixed_point.hpp gives the rounding rule).
#include <cstdint>
#include <vector>

#include "cnn/cnn_architecture.hpp"

namespace gpsplace::cnn {

struct TensorQuantisation {
  float scale = 1.0f;
  int32_t zero_point = 0;
};

struct Int8Layer {
  std::vector<int8_t> weight;        // PyTorch layout
  std::vector<float> weight_scale;   // [out]
  std::vector<int32_t> bias;         // [out], round(b / (s_in * weight_scale[c])), no zero point folded
  std::vector<int32_t> multiplier;   // [out], requantised layers (conv1, conv2, fc1, fc2)
  std::vector<int32_t> shift;        // [out]
  std::vector<float> output_scale;   // [out], fc3 only: action = output_scale[c] * acc
};

struct CnnInt8Model {
  CnnArchitecture architecture;
  // 8: the int8 scheme above throughout (kCnnFormatInt8). 16: the head's activations — the
  // concat (FC2's input) and FC2's output — int16 symmetric (zero point 0), the image path int8
  // (kCnnFormatInt8Head16, cnn_section.hpp).
  uint32_t head_bits = 8;
  // Indexed by CnnQuantTensor (cnn_section.hpp): input, conv1 out, conv2 out, concat, fc2 out,
  // feature points (soft-argmax only).
  TensorQuantisation tensors[kCnnQuantTensorCount];
  Int8Layer conv1, conv2, fc1, fc2, fc3;  // fc1 empty without FC1
  // Soft-argmax: e[d] = round(2^24 exp(-beta s_conv2 d)), d in [0, 255] (cnn_section.hpp).
  std::vector<uint32_t> soft_argmax_table;
  // Host-side record of QuantisationOptions::fc2_channel_scales (not exported: the runtime needs
  // only the multipliers and FC3's folded weights): channel k of FC2's output is
  // real = fc2_channel_scale[k] (q - zero_point). Empty = the tensor's scale for every channel.
  std::vector<float> fc2_channel_scale;
};

}  // namespace gpsplace::cnn
