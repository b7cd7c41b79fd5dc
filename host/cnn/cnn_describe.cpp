// CNN section description (cnn_describe.hpp).
#include "cnn/cnn_describe.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

#include "gpsplace/cnn.hpp"

namespace gpsplace::cnn {
namespace {

const char* kTensorNames[kCnnQuantTensorCount] = {"input",  "conv1_out", "conv2_out",
                                                  "concat", "fc2_out",   "feature_points"};

}  // namespace

std::string describe_cnn_section(const uint8_t* payload, uint32_t length) {
  using nlohmann::json;
  // The validator needs a 4-byte aligned view; copy when the caller's bytes are not.
  std::vector<uint32_t> aligned;
  const uint8_t* p = payload;
  if (payload != nullptr && reinterpret_cast<uintptr_t>(payload) % 4 != 0) {
    aligned.resize((length + 3) / 4);
    std::copy(payload, payload + length, reinterpret_cast<uint8_t*>(aligned.data()));
    p = reinterpret_cast<const uint8_t*>(aligned.data());
  }
  CnnModelView m;
  const CnnStatus status = validate_cnn_section(p, length, &m);
  json j;
  j["valid"] = status == CnnStatus::kOk;
  j["status"] = cnn_status_name(status);
  j["total_bytes"] = length;
  if (status != CnnStatus::kOk) return j.dump(2);

  const CnnDims& d = m.dims;
  const bool int8 = cnn_is_int8(m.format);
  const uint32_t wbytes = int8 ? 1 : 4;
  j["format"] = cnn_numeric_format_name(m.format);
  j["activation_layout"] = "HWC";
  j["image_features"] = cnn_soft_argmax(d) ? "spatial_soft_argmax" : "flatten";
  j["image"] = {d.image_height, d.image_width, d.image_channels};
  const uint32_t h1 = cnn_pool1_height(d), w1 = cnn_pool1_width(d);
  const uint32_t hf = cnn_feature_height(d), wf = cnn_feature_width(d);
  json layers = json::array();
  auto layer = [&](const char* name, const char* type, json in, json out, uint64_t weights,
                   uint32_t outputs, CnnLayer index) {
    json l = {{"name", name}, {"type", type}, {"input", in}, {"output", out}};
    if (weights > 0) {
      l["weights"] = weights;
      l["weight_bytes"] = weights * wbytes;
      l["bias_bytes"] = outputs * 4;
      l["weight_layout"] = std::string(type) == "conv3x3"
                               ? (int8 ? "OHWI" : "HWIO")
                               : (int8 ? "output-major" : "input-major");
      if (int8 && m.layers[index].shift != nullptr) {
        const int32_t* s = m.layers[index].shift;
        const int32_t* mul = m.layers[index].multiplier;
        l["shift_range"] = {*std::min_element(s, s + outputs), *std::max_element(s, s + outputs)};
        l["multiplier_range"] = {*std::min_element(mul, mul + outputs),
                                 *std::max_element(mul, mul + outputs)};
      }
      if (int8 && m.layers[index].output_scale != nullptr) {
        const float* os = m.layers[index].output_scale;
        l["output_scale"] = std::vector<float>(os, os + outputs);
      }
    }
    layers.push_back(l);
  };
  layer("conv1", "conv3x3", {d.image_height, d.image_width, d.image_channels},
        {d.image_height, d.image_width, d.conv1_channels}, cnn_conv1_weight_count(d),
        d.conv1_channels, kCnnConv1);
  layer("pool1", "maxpool2x2", {d.image_height, d.image_width, d.conv1_channels},
        {h1, w1, d.conv1_channels}, 0, 0, kCnnConv1);
  layer("conv2", "conv3x3", {h1, w1, d.conv1_channels}, {h1, w1, d.conv2_channels},
        cnn_conv2_weight_count(d), d.conv2_channels, kCnnConv2);
  if (d.pool_after_conv2) {
    layer("pool2", "maxpool2x2", {h1, w1, d.conv2_channels}, {hf, wf, d.conv2_channels}, 0, 0,
          kCnnConv2);
  }
  const uint32_t flat = cnn_flat_features(d);
  if (cnn_soft_argmax(d)) {
    layer("soft_argmax", "spatial_soft_argmax", {hf, wf, d.conv2_channels}, {flat}, 0, 0,
          kCnnConv2);
    json& l = layers.back();
    if (int8) {
      l["exp_table_bytes"] = 4 * kCnnSoftArgmaxTableSize;
      l["exp_table_last"] = m.soft_argmax_table[kCnnSoftArgmaxTableSize - 1];
    } else {
      l["softmax_gain"] = *m.softmax_gain_f32;
    }
  }
  if (d.fc1_outputs) {
    layer("fc1", "fully_connected", {flat}, {d.fc1_outputs}, cnn_fc1_weight_count(d),
          d.fc1_outputs, kCnnFc1);
  }
  layer("concat", "concat_joint_info", {d.fc1_outputs ? d.fc1_outputs : flat, d.joint_dim},
        {cnn_concat_inputs(d)}, 0, 0, kCnnFc2);
  layer("fc2", "fully_connected", {cnn_concat_inputs(d)}, {d.fc2_outputs},
        cnn_fc2_weight_count(d), d.fc2_outputs, kCnnFc2);
  layer("fc3", "fully_connected", {d.fc2_outputs}, {d.action_dim}, cnn_fc3_weight_count(d),
        d.action_dim, kCnnFc3);
  j["layers"] = layers;
  if (int8) {
    json tensors = json::array();
    const bool head16 = m.format == CnnNumericFormat::kInt8Head16;
    for (uint32_t t = 0; t < cnn_quant_tensor_count(d); ++t) {
      // The 16-bit head's tensors: the concat, FC2's output, and the feature points when they
      // are the concat (no FC1).
      const bool wide = head16 && (t == kCnnQuantConcat || t == kCnnQuantFc2Out ||
                                   (t == kCnnQuantFeaturePoints && d.fc1_outputs == 0));
      tensors.push_back({{"name", kTensorNames[t]},
                         {"bits", wide ? 16 : 8},
                         {"scale", m.quant[t].scale},
                         {"zero_point", m.quant[t].zero_point}});
    }
    j["tensors"] = tensors;
    j["rounding"] = "gemmlowp SaturatingRoundingDoublingHighMul + RoundingDivideByPOT";
  }
  uint64_t params = cnn_conv1_weight_count(d) + cnn_conv2_weight_count(d) +
                    cnn_fc1_weight_count(d) + cnn_fc2_weight_count(d) + cnn_fc3_weight_count(d);
  j["weight_count"] = params;
  return j.dump(2);
}

}  // namespace gpsplace::cnn
