#pragma once
// Payload layout of the two CNN sections of the parameter blob (blob.hpp reserves their type
// ids): kSectionCnnPolicy and kSectionObservationNormalisation. Same conventions as blob.hpp:
// little-endian, a 16-byte header of four u32 first, every array starting at a multiple of
// 16 bytes from the start of the payload, zero padding between arrays, weights read in place.
//
// ---- kSectionCnnPolicy ------------------------------------------------------------------
//   offset  field
//   0       u32 numeric_format   kCnnFormatFloat32 (1), kCnnFormatInt8 (2) or
//                                kCnnFormatInt8Head16 (3)
//   4       u32 image_height     H, pixels
//   8       u32 image_width      W, pixels
//   12      u32 image_channels   C (3 for RGB)
//   16      u32 conv1_channels   C1
//   20      u32 conv2_channels   C2
//   24      u32 pool_after_conv2 0 (Table I) or 1 (section IV.A.3 variant)
//   28      u32 fc1_outputs      F1; 0 = no FC1 (Fig. 3 variant: features feed FC2 directly)
//   32      u32 joint_dim        J: the network reads the first J entries of the state x
//                                (blob.hpp): 2n = 12, joint angles and velocities (Table I),
//                                or dX, with the end-effector points and their velocities
//                                (J - 1 of them and the step's phase with the normalisation
//                                section's phase_input)
//   36      u32 fc2_outputs      F2
//   40      u32 action_dim       A (6 joint increments, rad)
//   44      u32 image_features   kCnnFeaturesFlatten (0, Table I) or kCnnFeaturesSoftArgmax (1)
//   48      arrays (below)
//
// Network (Table I): image u8 HxWxC -> normalise -> Conv1 3x3 same +ReLU (H x W x C1)
//   -> max-pool 2x2 (H1 = H/2, W1 = W/2) -> Conv2 3x3 same +ReLU (H1 x W1 x C2)
//   -> [max-pool 2x2] (Hf x Wf x C2) -> image features -> [FC1 +ReLU (F1)]
//   -> concat [features, normalised joints] (Ncat = (F1 ? F1 : N) + J) -> FC2 +ReLU (F2)
//   -> FC3 (A). Pooling floors odd sizes (as PyTorch's max_pool2d).
// Image features:
//   flatten (Table I): the feature map itself, N = Hf*Wf*C2.
//   spatial soft-argmax (an option beyond Table I, the feature points of Levine et al.'s deep
//     visuomotor policies): per channel c a softmax over the Hf x Wf map with gain beta > 0,
//     p(y,x) = exp(beta a(y,x,c)) / sum exp(beta a), and its expected image position
//     feature[2c] = sum p u(x), feature[2c+1] = sum p v(y), u(x) = (2x - (Wf-1)) / (Wf-1),
//     v(y) = (2y - (Hf-1)) / (Hf-1), both in [-1, 1]; N = 2*C2, Hf, Wf >= 2. The features are
//     then linear in where a channel responds (e.g. the target), which lets the network
//     interpolate between the few target positions it is trained at.
//
// Activation layout: HWC (channel fastest) everywhere; the flattened feature index is
// (h*Wf + w)*C2 + c (the exporter permutes PyTorch's channel-major FC1 columns to match).
// HWC is chosen for the int8 kernels: one 3x3 kernel row of a conv output is kw*Cin
// consecutive bytes in both the input and the OHWI weights, a contiguous int8 dot product
// that the Cortex-M4 executes with SXTB16 + SMLAD (two MACs per cycle); CHW would split it
// into 3-element runs.
//
// Float32 arrays (kCnnFormatFloat32), in this order:
//   conv1 weights [3][3][C][C1] (HWIO), conv1 bias [C1]
//   conv2 weights [3][3][C1][C2] (HWIO), conv2 bias [C2]
//   if soft-argmax: softmax gain beta [1] (> 0)
//   if F1 > 0: fc1 weights [N][F1] (input-major), fc1 bias [F1]
//   fc2 weights [Ncat][F2] (input-major), fc2 bias [F2]
//   fc3 weights [F2][A] (input-major), fc3 bias [A]
//   Float weights are output-channel fastest: the float kernels then accumulate all outputs
//   of a pixel in lanes (vectorisable without reassociating any sum), so every target adds the
//   terms of each output in the same order and produces the same bits.
//
// Int8 arrays (kCnnFormatInt8), in this order:
//   tensor quantisation table: kCnnQuantTensorCount entries {f32 scale, i32 zero_point}:
//     input (normalised image), conv1 output, conv2 output (after ReLU and pooling),
//     concat (FC2 input; FC1 writes straight into it), fc2 output, and with soft-argmax the
//     feature points (FC1's input). real = scale*(q - zero_point). Without FC1 the image
//     features' entry (conv2 output, or feature points) must equal the concat entry.
//     The runtime reads only the fc2 output's zero point: a quantiser may requantise FC2's
//     channels at scales of their own (fc2 multipliers) and fold each one's ratio to the
//     table's scale into fc3's weights; the table's scale then describes FC3's input.
//   per conv layer (conv1, conv2): weights i8 [Cout][3][3][Cin] (OHWI), bias i32 [Cout],
//     multiplier i32 [Cout], shift i32 [Cout]
//   if soft-argmax: exp table u32 [256], e[d] = round(2^24 exp(-beta s_conv2 d)) for d = the
//     channel's maximum q minus a pixel's q: e[0] = 2^24, non-increasing. The soft-argmax sums
//     S = sum e, X = sum e (2x - (Wf-1)), Y = sum e (2y - (Hf-1)) are exact integers (64-bit);
//     the feature point X / (S (Wf-1)) is one float division, quantised as the joint values
//     are: q = clamp(round_half_away(f / s) + z, -128, 127).
//   per requantised FC layer (fc1 if F1 > 0, fc2): weights i8 [Nout][Nin] (output-major),
//     bias i32 [Nout], multiplier i32 [Nout], shift i32 [Nout]
//   fc3: weights i8 [A][F2], bias i32 [A], output_scale f32 [A]
//   Weights: symmetric per output channel, in [-127, 127], real w = s_w[c] * q.
//   Conv biases: round(b / (s_in * s_w[c])); the kernel accumulates bias + sum w*(x - z_in)
//     (padding taps contribute 0: the padded real value 0 is x = z_in).
//   FC biases have the input zero point folded in: round(b / (s_in s_w[c])) - z_in * sum w,
//     so the FC kernels accumulate bias + sum w*x (pure int8 x int8 dot products).
//   Requantisation (cnn_fixed_point.hpp): q_out = clamp(z_out + rescale(acc, M[c], shift[c]),
//     lo, 127) with M[c] * 2^(shift[c] - 31) = s_in * s_w[c] / s_out, M in [2^30, 2^31 - 1],
//     shift in [kCnnMinShift, kCnnMaxShift] (multipliers < 1 only). lo = z_out where a ReLU
//     follows (conv1, conv2, fc1, fc2), -128 otherwise.
//   fc3 output (the action, rad): output_scale[c] * acc with output_scale = s_in * s_w[c].
//
// Int8 with a 16-bit head (kCnnFormatInt8Head16, an option beyond the int8 scheme above): the
// same arrays in the same order and sizes; the image path (input, conv1, conv2, pools, the
// soft-argmax's map, FC1's input) is int8 as above, while the head's two activation tensors —
// the concat (FC2's input: FC1's outputs or the feature points, and the joint values) and FC2's
// output — are int16, symmetric: zero point 0, real = scale * q, q in [-32768, 32767]. Why: one
// int8 scale serves the whole concat, so the joint inputs' range (exploration outliers many
// standard deviations out) coarsens the image features' step there; 16 bits give 256 times finer
// steps. Weights stay int8 per output channel; biases int32 (no zero point to fold: the FC
// kernels accumulate bias + sum w*x with x int16). Requantisation is the same rule, clamped to
// [lo, 32767] (lo = 0 after a ReLU). The soft-argmax's feature points are quantised as the
// joint values are, to int16 when they are the concat (no FC1), to int8 as above when FC1 reads
// them. Constraints (validated): both head entries have zero point 0; without FC1 the image
// features must be the soft-argmax's (a flattened int8 map cannot be the int16 concat), with
// the feature points' entry equal to the concat's; every FC accumulator bound holds for
// |x| <= 32768.
//
// ---- kSectionObservationNormalisation -----------------------------------------------------
//   0  u32 joint_dim J     4  u32 image_channels C     8  u32 phase_input     12  u32 reserved 0
//   phase_input 0: the J joint inputs are the first J entries of the state x (blob.hpp);
//   1 (an option beyond Table I): the first J - 1 are, and the last is the control step's phase
//   t / (T - 1) in [0, 1] (T the blob's horizon), so that the network can follow the
//   time-varying controllers it imitates.
//   16 arrays: joint_mean [J], joint_std [J] (units of x: rad, rad/s, m, m/s), image_mean [C],
//      image_std [C]
//      (units of the pixel scaled to [0, 1]; a global normalisation repeats one value).
//   The network input is x = (u8 / 255 - image_mean[c]) / image_std[c] per pixel and
//   (j - joint_mean[k]) / joint_std[k] per joint value; std > 0.
#include <stddef.h>
#include <stdint.h>

namespace gpsplace {

constexpr uint32_t kCnnFormatFloat32 = 1;
constexpr uint32_t kCnnFormatInt8 = 2;
constexpr uint32_t kCnnFormatInt8Head16 = 3;  // int8 image path, int16 head activations

constexpr uint32_t kCnnFeaturesFlatten = 0;
constexpr uint32_t kCnnFeaturesSoftArgmax = 1;

// The int8 soft-argmax's exp table: entries and the fixed-point one (e[0]).
constexpr uint32_t kCnnSoftArgmaxTableSize = 256;
constexpr uint32_t kCnnSoftArgmaxTableOne = 1u << 24;

constexpr uint32_t kCnnSectionHeaderBytes = 48;   // header + architecture words
constexpr uint32_t kCnnArrayAlignment = 16;
constexpr uint32_t kCnnNormalisationHeaderBytes = 16;

// Maxima checked by the validator (every loop bound and every size product then fits u32).
constexpr uint32_t kCnnMaxImageSide = 1024;
constexpr uint32_t kCnnMaxImageChannels = 4;
constexpr uint32_t kCnnMaxConvChannels = 64;
constexpr uint32_t kCnnMaxFcOutputs = 1024;
constexpr uint32_t kCnnMaxJointDim = 64;
constexpr uint32_t kCnnMaxActionDim = 16;

constexpr int32_t kCnnMinShift = -31;
constexpr int32_t kCnnMaxShift = 0;
constexpr int32_t kCnnMinMultiplier = 1 << 30;

// Quantised tensors of the int8 format, in table order.
enum CnnQuantTensor : uint32_t {
  kCnnQuantInput = 0,
  kCnnQuantConv1Out = 1,
  kCnnQuantConv2Out = 2,
  kCnnQuantConcat = 3,
  kCnnQuantFc2Out = 4,
  kCnnQuantFeaturePoints = 5,  // soft-argmax sections only
  kCnnQuantTensorCount = 6     // entries of the largest table
};
constexpr uint32_t kCnnQuantEntryBytes = 8;

// Byte offsets of the header words.
namespace cnn_header_offset {
constexpr uint32_t kNumericFormat = 0;
constexpr uint32_t kImageHeight = 4;
constexpr uint32_t kImageWidth = 8;
constexpr uint32_t kImageChannels = 12;
constexpr uint32_t kConv1Channels = 16;
constexpr uint32_t kConv2Channels = 20;
constexpr uint32_t kPoolAfterConv2 = 24;
constexpr uint32_t kFc1Outputs = 28;
constexpr uint32_t kJointDim = 32;
constexpr uint32_t kFc2Outputs = 36;
constexpr uint32_t kActionDim = 40;
constexpr uint32_t kImageFeatures = 44;
}  // namespace cnn_header_offset

// Bytes an array of `bytes` occupies, padded to kCnnArrayAlignment (64-bit: never overflows for
// dimensions below the maxima).
constexpr uint64_t cnn_padded_bytes(uint64_t bytes) {
  return (bytes + kCnnArrayAlignment - 1) / kCnnArrayAlignment * kCnnArrayAlignment;
}

// The architecture words of a CNN section, and the sizes derived from them.
struct CnnDims {
  uint32_t image_height;
  uint32_t image_width;
  uint32_t image_channels;
  uint32_t conv1_channels;
  uint32_t conv2_channels;
  uint32_t pool_after_conv2;
  uint32_t fc1_outputs;
  uint32_t joint_dim;
  uint32_t fc2_outputs;
  uint32_t action_dim;
  uint32_t image_features;  // kCnnFeaturesFlatten or kCnnFeaturesSoftArgmax
};

constexpr bool cnn_soft_argmax(const CnnDims& d) { return d.image_features == kCnnFeaturesSoftArgmax; }

// Entries of the int8 section's tensor quantisation table.
constexpr uint32_t cnn_quant_tensor_count(const CnnDims& d) {
  return cnn_soft_argmax(d) ? kCnnQuantTensorCount : kCnnQuantFeaturePoints;
}

// Spatial size after Conv1 + pool (Conv2 keeps it), and of the flattened feature map.
constexpr uint32_t cnn_pool1_height(const CnnDims& d) { return d.image_height / 2; }
constexpr uint32_t cnn_pool1_width(const CnnDims& d) { return d.image_width / 2; }
constexpr uint32_t cnn_feature_height(const CnnDims& d) {
  return d.pool_after_conv2 ? cnn_pool1_height(d) / 2 : cnn_pool1_height(d);
}
constexpr uint32_t cnn_feature_width(const CnnDims& d) {
  return d.pool_after_conv2 ? cnn_pool1_width(d) / 2 : cnn_pool1_width(d);
}
// Image features N: the flattened map, or two coordinates per channel.
constexpr uint32_t cnn_flat_features(const CnnDims& d) {
  return cnn_soft_argmax(d) ? 2 * d.conv2_channels
                            : cnn_feature_height(d) * cnn_feature_width(d) * d.conv2_channels;
}
constexpr uint32_t cnn_concat_inputs(const CnnDims& d) {
  return (d.fc1_outputs ? d.fc1_outputs : cnn_flat_features(d)) + d.joint_dim;
}

// Weight counts of the five layers (FC1 is 0 when absent).
constexpr uint64_t cnn_conv1_weight_count(const CnnDims& d) {
  return 9ull * d.image_channels * d.conv1_channels;
}
constexpr uint64_t cnn_conv2_weight_count(const CnnDims& d) {
  return 9ull * d.conv1_channels * d.conv2_channels;
}
constexpr uint64_t cnn_fc1_weight_count(const CnnDims& d) {
  return static_cast<uint64_t>(cnn_flat_features(d)) * d.fc1_outputs;
}
constexpr uint64_t cnn_fc2_weight_count(const CnnDims& d) {
  return static_cast<uint64_t>(cnn_concat_inputs(d)) * d.fc2_outputs;
}
constexpr uint64_t cnn_fc3_weight_count(const CnnDims& d) {
  return static_cast<uint64_t>(d.fc2_outputs) * d.action_dim;
}

// Total payload bytes of a float32 section with these dims.
constexpr uint64_t cnn_float_section_bytes(const CnnDims& d) {
  return kCnnSectionHeaderBytes + cnn_padded_bytes(4 * cnn_conv1_weight_count(d)) +
         cnn_padded_bytes(4ull * d.conv1_channels) + cnn_padded_bytes(4 * cnn_conv2_weight_count(d)) +
         cnn_padded_bytes(4ull * d.conv2_channels) + (cnn_soft_argmax(d) ? cnn_padded_bytes(4) : 0) +
         (d.fc1_outputs ? cnn_padded_bytes(4 * cnn_fc1_weight_count(d)) +
                              cnn_padded_bytes(4ull * d.fc1_outputs)
                        : 0) +
         cnn_padded_bytes(4 * cnn_fc2_weight_count(d)) + cnn_padded_bytes(4ull * d.fc2_outputs) +
         cnn_padded_bytes(4 * cnn_fc3_weight_count(d)) + cnn_padded_bytes(4ull * d.action_dim);
}

// Bytes of one requantised int8 layer: weights, bias, multiplier, shift.
constexpr uint64_t cnn_int8_layer_bytes(uint64_t weights, uint32_t outputs) {
  return cnn_padded_bytes(weights) + 3 * cnn_padded_bytes(4ull * outputs);
}

// Total payload bytes of an int8 section with these dims (either int8 format: the 16-bit head
// changes no array's size).
constexpr uint64_t cnn_int8_section_bytes(const CnnDims& d) {
  return kCnnSectionHeaderBytes + cnn_padded_bytes(cnn_quant_tensor_count(d) * kCnnQuantEntryBytes) +
         cnn_int8_layer_bytes(cnn_conv1_weight_count(d), d.conv1_channels) +
         cnn_int8_layer_bytes(cnn_conv2_weight_count(d), d.conv2_channels) +
         (cnn_soft_argmax(d) ? cnn_padded_bytes(4ull * kCnnSoftArgmaxTableSize) : 0) +
         (d.fc1_outputs ? cnn_int8_layer_bytes(cnn_fc1_weight_count(d), d.fc1_outputs) : 0) +
         cnn_int8_layer_bytes(cnn_fc2_weight_count(d), d.fc2_outputs) +
         cnn_padded_bytes(cnn_fc3_weight_count(d)) + 2 * cnn_padded_bytes(4ull * d.action_dim);
}

// Total payload bytes of an observation-normalisation section.
constexpr uint64_t cnn_normalisation_section_bytes(uint32_t joint_dim, uint32_t image_channels) {
  return kCnnNormalisationHeaderBytes + 2 * cnn_padded_bytes(4ull * joint_dim) +
         2 * cnn_padded_bytes(4ull * image_channels);
}

}  // namespace gpsplace
