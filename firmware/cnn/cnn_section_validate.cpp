// Validation of a kSectionCnnPolicy payload (cnn.hpp, layout in cnn_section.hpp): everything the
// inference loop relies on is checked here once, so cnn_infer runs without checks.
#include <string.h>

#include "cnn_section_reader.hpp"
#include "gpsplace/cnn.hpp"

namespace gpsplace {
namespace {

using cnn_detail::read_u32;
using cnn_detail::SectionReader;

#define CNN_TRY(expr)                                \
  do {                                               \
    const CnnStatus cnn_try_status_ = (expr);        \
    if (cnn_try_status_ != CnnStatus::kOk) return cnn_try_status_; \
  } while (0)

CnnStatus check_dims(const CnnDims& d) {
  if (d.image_height == 0 || d.image_width == 0 || d.image_channels == 0 ||
      d.conv1_channels == 0 || d.conv2_channels == 0 || d.joint_dim == 0 ||
      d.fc2_outputs == 0 || d.action_dim == 0) {
    return CnnStatus::kDimensionZero;
  }
  if (d.pool_after_conv2 > 1) return CnnStatus::kBadPoolFlag;
  if (d.image_height > kCnnMaxImageSide || d.image_width > kCnnMaxImageSide ||
      d.image_channels > kCnnMaxImageChannels || d.conv1_channels > kCnnMaxConvChannels ||
      d.conv2_channels > kCnnMaxConvChannels || d.fc1_outputs > kCnnMaxFcOutputs ||
      d.fc2_outputs > kCnnMaxFcOutputs || d.joint_dim > kCnnMaxJointDim ||
      d.action_dim > kCnnMaxActionDim) {
    return CnnStatus::kDimensionTooLarge;
  }
  if (d.image_features != kCnnFeaturesFlatten && d.image_features != kCnnFeaturesSoftArgmax) {
    return CnnStatus::kUnknownImageFeatures;
  }
  // The soft-argmax's coordinates divide by Wf - 1 and Hf - 1.
  const uint32_t min_side = cnn_soft_argmax(d) ? 2 : 1;
  if (cnn_feature_height(d) < min_side || cnn_feature_width(d) < min_side) {
    return CnnStatus::kImageTooSmall;
  }
  return CnnStatus::kOk;
}

CnnStatus take_finite(SectionReader* reader, uint64_t count, const float** out) {
  CNN_TRY(reader->take_array(count, out));
  // take_array bounded count by the section's length, so it fits 32 bits.
  return all_finite(*out, static_cast<uint32_t>(count)) ? CnnStatus::kOk : CnnStatus::kNonFiniteValue;
}

CnnStatus read_float_layer(SectionReader* reader, uint64_t weights, uint32_t outputs,
                           CnnLayerView* layer) {
  CNN_TRY(take_finite(reader, weights, &layer->weights_f32));
  return take_finite(reader, outputs, &layer->bias_f32);
}

// Int8 weights of `outputs` rows of `row` elements, in [-127, 127]; bias such that the worst
// accumulator |bias| + max|x| * sum|w| stays inside int32 (then so does every partial sum).
CnnStatus read_int8_weights(SectionReader* reader, uint32_t outputs, uint64_t row,
                            int64_t max_abs_input, CnnLayerView* layer) {
  CNN_TRY(reader->take_array(row * outputs, &layer->weights_s8));
  CNN_TRY(reader->take_array(outputs, &layer->bias_s32));
  for (uint64_t k = 0; k < row * outputs; ++k) {
    if (layer->weights_s8[k] == -128) return CnnStatus::kWeightOutOfRange;
  }
  for (uint32_t o = 0; o < outputs; ++o) {
    int64_t bound = layer->bias_s32[o] < 0 ? -static_cast<int64_t>(layer->bias_s32[o])
                                           : static_cast<int64_t>(layer->bias_s32[o]);
    int64_t abs_weights = 0;
    const int8_t* w = layer->weights_s8 + o * row;
    for (uint64_t k = 0; k < row; ++k) abs_weights += w[k] < 0 ? -w[k] : w[k];
    bound += abs_weights * max_abs_input;
    if (bound > INT32_MAX) return CnnStatus::kAccumulatorOverflow;
  }
  return CnnStatus::kOk;
}

CnnStatus read_requantisation(SectionReader* reader, uint32_t outputs, CnnLayerView* layer) {
  CNN_TRY(reader->take_array(outputs, &layer->multiplier));
  CNN_TRY(reader->take_array(outputs, &layer->shift));
  for (uint32_t o = 0; o < outputs; ++o) {
    if (layer->multiplier[o] < kCnnMinMultiplier) return CnnStatus::kMultiplierOutOfRange;
  }
  for (uint32_t o = 0; o < outputs; ++o) {
    if (layer->shift[o] < kCnnMinShift || layer->shift[o] > kCnnMaxShift) {
      return CnnStatus::kShiftOutOfRange;
    }
  }
  return CnnStatus::kOk;
}

CnnStatus read_float_model(SectionReader* reader, CnnModelView* m) {
  const CnnDims& d = m->dims;
  CNN_TRY(read_float_layer(reader, cnn_conv1_weight_count(d), d.conv1_channels,
                           &m->layers[kCnnConv1]));
  CNN_TRY(read_float_layer(reader, cnn_conv2_weight_count(d), d.conv2_channels,
                           &m->layers[kCnnConv2]));
  if (cnn_soft_argmax(d)) {
    CNN_TRY(reader->take_array(1, &m->softmax_gain_f32));
    // beta > 0 (and finite) keeps every exponent beta (a - max a) <= 0: no overflow.
    if (!finite_bits(*m->softmax_gain_f32) || !(*m->softmax_gain_f32 > 0.0f)) {
      return CnnStatus::kBadSoftmaxGain;
    }
  }
  if (d.fc1_outputs) {
    CNN_TRY(read_float_layer(reader, cnn_fc1_weight_count(d), d.fc1_outputs,
                             &m->layers[kCnnFc1]));
  }
  CNN_TRY(read_float_layer(reader, cnn_fc2_weight_count(d), d.fc2_outputs, &m->layers[kCnnFc2]));
  return read_float_layer(reader, cnn_fc3_weight_count(d), d.action_dim, &m->layers[kCnnFc3]);
}

CnnStatus read_int8_model(SectionReader* reader, CnnModelView* m) {
  const CnnDims& d = m->dims;
  const void* table = nullptr;
  const uint32_t tensors = cnn_quant_tensor_count(d);
  CNN_TRY(reader->take(tensors, kCnnQuantEntryBytes, &table));
  const uint8_t* entry = static_cast<const uint8_t*>(table);
  for (uint32_t t = 0; t < tensors; ++t) {
    memcpy(&m->quant[t].scale, entry + t * kCnnQuantEntryBytes, 4);
    memcpy(&m->quant[t].zero_point, entry + t * kCnnQuantEntryBytes + 4, 4);
    if (!finite_bits(m->quant[t].scale) || !(m->quant[t].scale > 0.0f)) {
      return CnnStatus::kNonPositiveScale;
    }
    if (m->quant[t].zero_point < -128 || m->quant[t].zero_point > 127) {
      return CnnStatus::kZeroPointOutOfRange;
    }
  }
  // The 16-bit head: int16 symmetric concat and FC2 output; without FC1 its features must be
  // the soft-argmax's (computed in float, then quantised to int16).
  const bool head16 = m->format == CnnNumericFormat::kInt8Head16;
  if (head16) {
    if (m->quant[kCnnQuantConcat].zero_point != 0 || m->quant[kCnnQuantFc2Out].zero_point != 0) {
      return CnnStatus::kHeadZeroPointNotZero;
    }
    if (d.fc1_outputs == 0 && !cnn_soft_argmax(d)) return CnnStatus::kHeadNeedsFeaturePoints;
  }
  // Without FC1 the image features are written straight into the concat tensor.
  const uint32_t features = cnn_soft_argmax(d) ? kCnnQuantFeaturePoints : kCnnQuantConv2Out;
  if (d.fc1_outputs == 0 &&
      (memcmp(entry + features * kCnnQuantEntryBytes,
              entry + kCnnQuantConcat * kCnnQuantEntryBytes, kCnnQuantEntryBytes) != 0)) {
    return CnnStatus::kConcatQuantisationMismatch;
  }
  // Conv inputs enter as (x - z): |x - z| <= 255. FC inputs enter as x: |x| <= 128, or
  // |x| <= 32768 for the 16-bit head's FC2 and FC3 (FC1 still reads int8).
  const int64_t head_input = head16 ? 32768 : 128;
  CNN_TRY(read_int8_weights(reader, d.conv1_channels, 9ull * d.image_channels, 255,
                            &m->layers[kCnnConv1]));
  CNN_TRY(read_requantisation(reader, d.conv1_channels, &m->layers[kCnnConv1]));
  CNN_TRY(read_int8_weights(reader, d.conv2_channels, 9ull * d.conv1_channels, 255,
                            &m->layers[kCnnConv2]));
  CNN_TRY(read_requantisation(reader, d.conv2_channels, &m->layers[kCnnConv2]));
  if (cnn_soft_argmax(d)) {
    const uint32_t* e = nullptr;
    CNN_TRY(reader->take_array(kCnnSoftArgmaxTableSize, &e));
    // e[0] = one and non-increasing: every sum S >= 2^24 (no division by zero) and, with
    // Hf*Wf <= 2^20 and |2x - (Wf-1)| < 2^11, |X|, |Y| < 2^55 (no 64-bit overflow).
    if (e[0] != kCnnSoftArgmaxTableOne) return CnnStatus::kBadSoftArgmaxTable;
    for (uint32_t k = 1; k < kCnnSoftArgmaxTableSize; ++k) {
      if (e[k] > e[k - 1]) return CnnStatus::kBadSoftArgmaxTable;
    }
    m->soft_argmax_table = e;
  }
  if (d.fc1_outputs) {
    CNN_TRY(read_int8_weights(reader, d.fc1_outputs, cnn_flat_features(d), 128,
                              &m->layers[kCnnFc1]));
    CNN_TRY(read_requantisation(reader, d.fc1_outputs, &m->layers[kCnnFc1]));
  }
  CNN_TRY(read_int8_weights(reader, d.fc2_outputs, cnn_concat_inputs(d), head_input,
                            &m->layers[kCnnFc2]));
  CNN_TRY(read_requantisation(reader, d.fc2_outputs, &m->layers[kCnnFc2]));
  CNN_TRY(read_int8_weights(reader, d.action_dim, d.fc2_outputs, head_input,
                            &m->layers[kCnnFc3]));
  CNN_TRY(reader->take_array(d.action_dim, &m->layers[kCnnFc3].output_scale));
  for (uint32_t o = 0; o < d.action_dim; ++o) {
    const float s = m->layers[kCnnFc3].output_scale[o];
    if (!finite_bits(s) || !(s > 0.0f)) return CnnStatus::kNonPositiveScale;
  }
  return CnnStatus::kOk;
}

}  // namespace

CnnStatus validate_cnn_section(const uint8_t* payload, uint32_t length, CnnModelView* out) {
  if (payload == nullptr || out == nullptr) return CnnStatus::kNullArgument;
  if ((reinterpret_cast<uintptr_t>(payload) & 3u) != 0) return CnnStatus::kMisalignedBuffer;
  if (length < kCnnSectionHeaderBytes) return CnnStatus::kTruncated;

  CnnModelView m;
  memset(&m, 0, sizeof(m));
  const uint32_t format = read_u32(payload + cnn_header_offset::kNumericFormat);
  if (format != kCnnFormatFloat32 && format != kCnnFormatInt8 && format != kCnnFormatInt8Head16) {
    return CnnStatus::kUnknownNumericFormat;
  }
  m.format = static_cast<CnnNumericFormat>(format);
  CnnDims& d = m.dims;
  d.image_height = read_u32(payload + cnn_header_offset::kImageHeight);
  d.image_width = read_u32(payload + cnn_header_offset::kImageWidth);
  d.image_channels = read_u32(payload + cnn_header_offset::kImageChannels);
  d.conv1_channels = read_u32(payload + cnn_header_offset::kConv1Channels);
  d.conv2_channels = read_u32(payload + cnn_header_offset::kConv2Channels);
  d.pool_after_conv2 = read_u32(payload + cnn_header_offset::kPoolAfterConv2);
  d.fc1_outputs = read_u32(payload + cnn_header_offset::kFc1Outputs);
  d.joint_dim = read_u32(payload + cnn_header_offset::kJointDim);
  d.fc2_outputs = read_u32(payload + cnn_header_offset::kFc2Outputs);
  d.action_dim = read_u32(payload + cnn_header_offset::kActionDim);
  d.image_features = read_u32(payload + cnn_header_offset::kImageFeatures);
  CNN_TRY(check_dims(d));

  const uint64_t expected = format == kCnnFormatFloat32 ? cnn_float_section_bytes(d)
                                                        : cnn_int8_section_bytes(d);
  if (expected != length) return CnnStatus::kSectionLengthMismatch;

  SectionReader reader(payload, kCnnSectionHeaderBytes);
  CNN_TRY(format == kCnnFormatFloat32 ? read_float_model(&reader, &m)
                                      : read_int8_model(&reader, &m));
  *out = m;
  return CnnStatus::kOk;
}

}  // namespace gpsplace
