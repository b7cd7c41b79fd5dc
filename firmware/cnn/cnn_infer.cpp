// CNN policy forward pass (cnn.hpp): the Table I network, or its soft-argmax variant, on
// validated, prepared buffers. The only check is the caller's image size; everything else was
// validated by validate_cnn_section and cnn_prepare.
#include "gpsplace/cnn.hpp"
#include "gpsplace/cnn_fixed_point.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {
namespace {

void infer_f32(const CnnModelView& m, const CnnWorkspace& ws, const uint8_t* pixels,
               const float* joint_info, float* action) {
  const CnnDims& d = m.dims;
  float* ping = static_cast<float*>(ws.ping);
  float* pong = static_cast<float*>(ws.pong);
  float* concat = static_cast<float*>(ws.concat);
  float* fc2_out = static_cast<float*>(ws.fc2_out);
  const uint32_t pixel_count = d.image_height * d.image_width;
  const uint32_t channels = d.image_channels;
  for (uint32_t p = 0; p < pixel_count; ++p) {
    for (uint32_t c = 0; c < channels; ++c) {
      ping[p * channels + c] = ws.image_lut_f32[c * 256 + pixels[p * channels + c]];
    }
  }
  const CnnLayerView* L = m.layers;
  cnn_conv3x3_f32(ping, d.image_height, d.image_width, channels, L[kCnnConv1].weights_f32,
                  L[kCnnConv1].bias_f32, d.conv1_channels, true, pong);
  const uint32_t h1 = cnn_pool1_height(d), w1 = cnn_pool1_width(d);
  cnn_maxpool2x2_f32(pong, d.image_height, d.image_width, d.conv1_channels, ping);
  cnn_conv3x3_f32(ping, h1, w1, d.conv1_channels, L[kCnnConv2].weights_f32,
                  L[kCnnConv2].bias_f32, d.conv2_channels, true, pong);
  const float* features = pong;
  if (d.pool_after_conv2) {
    cnn_maxpool2x2_f32(pong, h1, w1, d.conv2_channels, ping);
    features = ping;
  }
  const uint32_t flat = cnn_flat_features(d);
  if (cnn_soft_argmax(d)) {
    // Feature points: into FC1's input buffer, or straight into the concat.
    float* points = d.fc1_outputs ? static_cast<float*>(ws.feature_points) : concat;
    cnn_soft_argmax_f32(features, cnn_feature_height(d), cnn_feature_width(d), d.conv2_channels,
                        *m.softmax_gain_f32, points);
    features = points;
  }
  uint32_t n_features = flat;
  if (d.fc1_outputs) {
    cnn_fully_connected_f32(features, flat, L[kCnnFc1].weights_f32, L[kCnnFc1].bias_f32,
                            d.fc1_outputs, true, concat);
    n_features = d.fc1_outputs;
  } else if (features != concat) {
    for (uint32_t i = 0; i < flat; ++i) concat[i] = features[i];
  }
  const ObservationNormalisationView& n = m.normalisation;
  for (uint32_t k = 0; k < d.joint_dim; ++k) {
    concat[n_features + k] = (joint_info[k] - n.joint_mean[k]) / n.joint_std[k];
  }
  cnn_fully_connected_f32(concat, n_features + d.joint_dim, L[kCnnFc2].weights_f32,
                          L[kCnnFc2].bias_f32, d.fc2_outputs, true, fc2_out);
  cnn_fully_connected_f32(fc2_out, d.fc2_outputs, L[kCnnFc3].weights_f32, L[kCnnFc3].bias_f32,
                          d.action_dim, false, action);
}

CnnRequantisation requantisation(const CnnLayerView& layer, const CnnQuantParams& out) {
  CnnRequantisation r;
  r.multiplier = layer.multiplier;
  r.shift = layer.shift;
  r.output_zero_point = out.zero_point;
  r.activation_min = out.zero_point;  // every requantised layer of Table I is followed by a ReLU
  return r;
}

// The int8 image path, shared by both int8 formats: input lookup, Conv1, pool, Conv2, [pool].
// Returns the feature map (in ws.ping or ws.pong).
const int8_t* infer_s8_image_path(const CnnModelView& m, const CnnWorkspace& ws,
                                  const uint8_t* pixels) {
  const CnnDims& d = m.dims;
  int8_t* ping = static_cast<int8_t*>(ws.ping);
  int8_t* pong = static_cast<int8_t*>(ws.pong);
  const uint32_t pixel_count = d.image_height * d.image_width;
  const uint32_t channels = d.image_channels;
  if (channels == 3) {
    // RGB: one pass over the pixels with the three tables at fixed offsets (fewer than half
    // the instructions of the generic loop on the Cortex-M4).
    const int8_t* const lut = ws.image_lut_s8;
    for (uint32_t p = 0; p < 3 * pixel_count; p += 3) {
      ping[p] = lut[pixels[p]];
      ping[p + 1] = lut[256 + pixels[p + 1]];
      ping[p + 2] = lut[512 + pixels[p + 2]];
    }
  } else {
    for (uint32_t p = 0; p < pixel_count; ++p) {
      for (uint32_t c = 0; c < channels; ++c) {
        ping[p * channels + c] = ws.image_lut_s8[c * 256 + pixels[p * channels + c]];
      }
    }
  }
  const CnnLayerView* L = m.layers;
  const CnnQuantParams* q = m.quant;
  cnn_conv3x3_s8(ping, d.image_height, d.image_width, channels, q[kCnnQuantInput].zero_point,
                 L[kCnnConv1].weights_s8, L[kCnnConv1].bias_s32, d.conv1_channels,
                 requantisation(L[kCnnConv1], q[kCnnQuantConv1Out]), ws.scratch, pong);
  const uint32_t h1 = cnn_pool1_height(d), w1 = cnn_pool1_width(d);
  cnn_maxpool2x2_s8(pong, d.image_height, d.image_width, d.conv1_channels, ping);
  cnn_conv3x3_s8(ping, h1, w1, d.conv1_channels, q[kCnnQuantConv1Out].zero_point,
                 L[kCnnConv2].weights_s8, L[kCnnConv2].bias_s32, d.conv2_channels,
                 requantisation(L[kCnnConv2], q[kCnnQuantConv2Out]), ws.scratch, pong);
  if (d.pool_after_conv2) {
    cnn_maxpool2x2_s8(pong, h1, w1, d.conv2_channels, ping);
    return ping;
  }
  return pong;
}

// The soft-argmax's feature points of `map`, int8 at their own quantisation, written to `out`
// (FC1's input, or without FC1 the 8-bit concat, whose parameters are validated to be equal).
const int8_t* soft_argmax_points_s8(const CnnModelView& m, const int8_t* map, int8_t* out) {
  const CnnDims& d = m.dims;
  const CnnQuantParams fp = m.quant[kCnnQuantFeaturePoints];
  cnn_soft_argmax_s8(map, cnn_feature_height(d), cnn_feature_width(d), d.conv2_channels,
                     m.soft_argmax_table, fp.scale, fp.zero_point, out);
  return out;
}

// The normalised joint value k, quantised at `scale` and `zero_point` to [lo, hi].
inline int32_t quantise_joint(const ObservationNormalisationView& n, const float* joint_info,
                              uint32_t k, float scale, int32_t zero_point, int32_t lo, int32_t hi) {
  const float x = (joint_info[k] - n.joint_mean[k]) / n.joint_std[k];
  const int32_t v = cnn_round_clamp(x / scale, -65536, 65536) + zero_point;
  return v < lo ? lo : (v > hi ? hi : v);
}

void infer_s8(const CnnModelView& m, const CnnWorkspace& ws, const uint8_t* pixels,
              const float* joint_info, float* action) {
  const CnnDims& d = m.dims;
  int8_t* concat = static_cast<int8_t*>(ws.concat);
  int8_t* fc2_out = static_cast<int8_t*>(ws.fc2_out);
  const CnnLayerView* L = m.layers;
  const CnnQuantParams* q = m.quant;
  const int8_t* features = infer_s8_image_path(m, ws, pixels);
  const uint32_t flat = cnn_flat_features(d);
  if (cnn_soft_argmax(d)) {
    features = soft_argmax_points_s8(
        m, features, d.fc1_outputs ? static_cast<int8_t*>(ws.feature_points) : concat);
  }
  uint32_t n_features = flat;
  if (d.fc1_outputs) {
    // FC1 writes straight into the concat tensor's scale.
    cnn_fully_connected_s8(features, flat, L[kCnnFc1].weights_s8, L[kCnnFc1].bias_s32,
                           d.fc1_outputs, requantisation(L[kCnnFc1], q[kCnnQuantConcat]),
                           concat);
    n_features = d.fc1_outputs;
  } else if (features != concat) {
    for (uint32_t i = 0; i < flat; ++i) concat[i] = features[i];  // same params (validated)
  }
  // Joint info: normalise, then quantise into the concat (FC2 input) scale.
  const CnnQuantParams cat = q[kCnnQuantConcat];
  for (uint32_t k = 0; k < d.joint_dim; ++k) {
    concat[n_features + k] = static_cast<int8_t>(
        quantise_joint(m.normalisation, joint_info, k, cat.scale, cat.zero_point, -128, 127));
  }
  cnn_fully_connected_s8(concat, n_features + d.joint_dim, L[kCnnFc2].weights_s8,
                         L[kCnnFc2].bias_s32, d.fc2_outputs,
                         requantisation(L[kCnnFc2], q[kCnnQuantFc2Out]), fc2_out);
  cnn_fully_connected_s8_dequantise(fc2_out, d.fc2_outputs, L[kCnnFc3].weights_s8,
                                    L[kCnnFc3].bias_s32, d.action_dim,
                                    L[kCnnFc3].output_scale, action);
}

// kCnnFormatInt8Head16: the int8 image path, then the head on int16 activations (zero point 0).
// Without FC1 the features are the soft-argmax's (validated), quantised straight to int16.
void infer_s8_head16(const CnnModelView& m, const CnnWorkspace& ws, const uint8_t* pixels,
                     const float* joint_info, float* action) {
  const CnnDims& d = m.dims;
  int16_t* concat = static_cast<int16_t*>(ws.concat);
  int16_t* fc2_out = static_cast<int16_t*>(ws.fc2_out);
  const CnnLayerView* L = m.layers;
  const CnnQuantParams* q = m.quant;
  const int8_t* features = infer_s8_image_path(m, ws, pixels);
  uint32_t n_features = cnn_flat_features(d);
  if (d.fc1_outputs) {
    if (cnn_soft_argmax(d)) {
      features = soft_argmax_points_s8(m, features, static_cast<int8_t*>(ws.feature_points));
    }
    cnn_fully_connected_s8_to_s16(features, n_features, L[kCnnFc1].weights_s8,
                                  L[kCnnFc1].bias_s32, d.fc1_outputs,
                                  requantisation(L[kCnnFc1], q[kCnnQuantConcat]), concat);
    n_features = d.fc1_outputs;
  } else {
    cnn_soft_argmax_s8_to_s16(features, cnn_feature_height(d), cnn_feature_width(d),
                              d.conv2_channels, m.soft_argmax_table, q[kCnnQuantConcat].scale,
                              concat);
  }
  const float cat_scale = q[kCnnQuantConcat].scale;
  for (uint32_t k = 0; k < d.joint_dim; ++k) {
    concat[n_features + k] = static_cast<int16_t>(
        quantise_joint(m.normalisation, joint_info, k, cat_scale, 0, -32768, 32767));
  }
  cnn_fully_connected_s16(concat, n_features + d.joint_dim, L[kCnnFc2].weights_s8,
                          L[kCnnFc2].bias_s32, d.fc2_outputs,
                          requantisation(L[kCnnFc2], q[kCnnQuantFc2Out]), fc2_out);
  cnn_fully_connected_s16_dequantise(fc2_out, d.fc2_outputs, L[kCnnFc3].weights_s8,
                                     L[kCnnFc3].bias_s32, d.action_dim,
                                     L[kCnnFc3].output_scale, action);
}

}  // namespace

CnnStatus cnn_infer(const CnnModelView& model, const CnnWorkspace& workspace,
                    const CnnImage& image, const float* joint_info, float* action) {
  if (image.pixels == nullptr || joint_info == nullptr || action == nullptr) {
    return CnnStatus::kNullArgument;
  }
  if (image.height != model.dims.image_height || image.width != model.dims.image_width ||
      image.channels != model.dims.image_channels) {
    return CnnStatus::kImageSizeMismatch;
  }
  switch (model.format) {
    case CnnNumericFormat::kFloat32:
      infer_f32(model, workspace, image.pixels, joint_info, action);
      break;
    case CnnNumericFormat::kInt8:
      infer_s8(model, workspace, image.pixels, joint_info, action);
      break;
    case CnnNumericFormat::kInt8Head16:
      infer_s8_head16(model, workspace, image.pixels, joint_info, action);
      break;
  }
  return CnnStatus::kOk;
}

}  // namespace gpsplace
