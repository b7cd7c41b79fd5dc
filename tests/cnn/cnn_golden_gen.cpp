// Writes the CNN golden vectors as a C++ header (argv[1]) for target/cnn_golden_check.cpp: small
// networks (16x16 image, FC1 = 26: Table I's flattened features and the spatial soft-argmax
// variant; the same and soft-argmax without FC1 with the int8 blob's 16-bit head) from
// libtorch's initialisation, their float and int8 sections, the shared
// normalisation section and inputs, libtorch's actions, the host runtime's float actions and the
// integer reference's int8 actions (both as exact bit patterns).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cnn/cnn_export.hpp"
#include "cnn/cnn_int8_reference.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn/policy_net.hpp"
#include "cnn_test_util.hpp"

namespace {

using namespace gpsplace;
using namespace gpsplace::cnn;

// Before element i of an initializer list with `per_line` elements per line.
const char* separator(size_t i, size_t per_line) {
  if (i == 0) return "\n  ";
  return i % per_line ? "," : ",\n  ";
}

void bytes(std::FILE* f, const char* name, const std::vector<uint8_t>& v) {
  std::fprintf(f, "alignas(16) const uint8_t %s[%zu] = {", name, v.size());
  for (size_t i = 0; i < v.size(); ++i) std::fprintf(f, "%s%u", separator(i, 24), v[i]);
  std::fprintf(f, "};\n");
}

void floats(std::FILE* f, const char* name, const std::vector<float>& v) {
  std::fprintf(f, "const float %s[%zu] = {", name, v.size());
  for (size_t i = 0; i < v.size(); ++i) std::fprintf(f, "%s%af", separator(i, 6), v[i]);
  std::fprintf(f, "};\n");
}

void bits(std::FILE* f, const char* name, const std::vector<float>& v) {
  std::fprintf(f, "const uint32_t %s[%zu] = {", name, v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    uint32_t b;
    std::memcpy(&b, &v[i], 4);
    std::fprintf(f, "%s0x%08xu", separator(i, 6), b);
  }
  std::fprintf(f, "};\n");
}

// One golden network: its sections and the expected actions on the shared inputs.
struct GoldenModel {
  std::string name;
  std::vector<uint8_t> float_section, int8_section;
  std::vector<float> torch_actions, float_actions, int8_actions;
  size_t arena = 0;
};

bool make_model(const char* name, const CnnArchitecture& a, uint64_t seed, float softmax_gain,
                const ObservationNormalisation& norm, const std::vector<uint8_t>& images,
                const std::vector<float>& joints, size_t samples, size_t calibration,
                const std::vector<uint8_t>& norm_section, GoldenModel* out, uint32_t head_bits = 8) {
  CnnPolicyNet net(a, seed);
  net.set_normalisation(norm);
  CnnFloatWeights w = net.weights();
  if (a.soft_argmax) {
    w.softmax_gain = {softmax_gain};  // sharper than libtorch's start (1): peaks matter
    if (!net.set_weights(w)) return false;
    w = net.weights();
  }
  std::string error;
  CnnInt8Model q;
  QuantisationOptions options;
  options.head_bits = head_bits;
  if (!quantise_cnn(w, norm, images.data(), joints.data(), calibration, &q, &error, options)) {
    std::fprintf(stderr, "cnn_golden_gen: %s: %s\n", name, error.c_str());
    return false;
  }
  out->name = name;
  out->float_section = export_cnn_section_float32(w);
  out->int8_section = export_cnn_section_int8(q, &error);
  const test::RuntimeModel rt(out->float_section, norm_section);
  const test::RuntimeModel rt_q(out->int8_section, norm_section);
  if (rt.status != CnnStatus::kOk || rt_q.status != CnnStatus::kOk) {
    std::fprintf(stderr, "cnn_golden_gen: %s: section rejected\n", name);
    return false;
  }
  out->torch_actions = net.forward(images.data(), joints.data(), samples);
  out->float_actions.assign(samples * a.action_dim, 0.0f);
  for (size_t s = 0; s < samples; ++s) {
    rt.infer(images.data() + s * a.image_bytes(), joints.data() + s * a.joint_dim,
             out->float_actions.data() + s * a.action_dim);
    const CnnInt8Activations r = cnn_int8_reference(q, norm, images.data() + s * a.image_bytes(),
                                                    joints.data() + s * a.joint_dim);
    out->int8_actions.insert(out->int8_actions.end(), r.action.begin(), r.action.end());
  }
  out->arena = std::max(cnn_arena_bytes(rt.view), cnn_arena_bytes(rt_q.view));
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: cnn_golden_gen <output header>\n");
    return 2;
  }
  // Table I's network and its soft-argmax variant, at 16x16 pixels, on the same inputs.
  const CnnArchitecture a = test::small_architecture(16, false, 26);
  CnnArchitecture soft = a;
  soft.soft_argmax = true;
  const size_t samples = 3, calibration = 8;
  const std::vector<uint8_t> images = test::random_images(a, calibration, 91);
  const std::vector<float> joints = test::random_joints(a, calibration, 92);
  const ObservationNormalisation norm = fit_observation_normalisation(
      a, images.data(), joints.data(), calibration, ImageNormalisation::kPerChannel);
  const std::vector<uint8_t> norm_section = export_observation_normalisation_section(norm);
  // The same two with the int8 blob's 16-bit head (kCnnFormatInt8Head16), and the soft-argmax
  // network without FC1, whose feature points are the int16 concat.
  CnnArchitecture soft_no_fc1 = soft;
  soft_no_fc1.fc1_outputs = 0;
  std::vector<GoldenModel> models(5);
  if (!make_model("table_i", a, 93, 0.0f, norm, images, joints, samples, calibration, norm_section,
                  &models[0]) ||
      !make_model("soft_argmax", soft, 94, 4.0f, norm, images, joints, samples, calibration,
                  norm_section, &models[1]) ||
      !make_model("table_i_head16", a, 95, 0.0f, norm, images, joints, samples, calibration,
                  norm_section, &models[2], 16) ||
      !make_model("soft_argmax_head16", soft, 96, 4.0f, norm, images, joints, samples, calibration,
                  norm_section, &models[3], 16) ||
      !make_model("soft_argmax_no_fc1_head16", soft_no_fc1, 97, 4.0f, norm, images, joints, samples,
                  calibration, norm_section, &models[4], 16)) {
    return 1;
  }
  size_t arena = 0;
  for (const GoldenModel& m : models) arena = std::max(arena, m.arena);

  std::FILE* f = std::fopen(argv[1], "w");
  if (f == nullptr) {
    std::perror(argv[1]);
    return 1;
  }
  std::fprintf(f, "#pragma once\n// Generated by cnn_golden_gen: CNN golden vectors. Do not edit.\n");
  std::fprintf(f, "#include <stdint.h>\n\nnamespace gpsplace {\n\n");
  std::fprintf(f, "constexpr uint32_t kCnnGoldenSamples = %zu;\n", samples);
  std::fprintf(f, "constexpr uint32_t kCnnGoldenImageHeight = %u;\n", a.image_height);
  std::fprintf(f, "constexpr uint32_t kCnnGoldenImageWidth = %u;\n", a.image_width);
  std::fprintf(f, "constexpr uint32_t kCnnGoldenImageChannels = %u;\n", a.image_channels);
  std::fprintf(f, "constexpr uint32_t kCnnGoldenImageBytes = %u;\n", a.image_bytes());
  std::fprintf(f, "constexpr uint32_t kCnnGoldenJointDim = %u;\n", a.joint_dim);
  std::fprintf(f, "constexpr uint32_t kCnnGoldenActionDim = %u;\n", a.action_dim);
  std::fprintf(f, "constexpr uint32_t kCnnGoldenArenaBytes = %zu;\n\n", arena);
  bytes(f, "kCnnGoldenNormalisationSection", norm_section);
  bytes(f, "kCnnGoldenImages",
        std::vector<uint8_t>(images.begin(), images.begin() + samples * a.image_bytes()));
  floats(f, "kCnnGoldenJoints",
         std::vector<float>(joints.begin(), joints.begin() + samples * a.joint_dim));
  for (size_t k = 0; k < models.size(); ++k) {
    const GoldenModel& m = models[k];
    const std::string p = "kCnnGolden" + std::to_string(k);
    bytes(f, (p + "FloatSection").c_str(), m.float_section);
    bytes(f, (p + "Int8Section").c_str(), m.int8_section);
    floats(f, (p + "TorchActions").c_str(), m.torch_actions);
    bits(f, (p + "FloatActionBits").c_str(), m.float_actions);
    bits(f, (p + "Int8ActionBits").c_str(), m.int8_actions);
  }
  std::fprintf(f, "\nstruct CnnGoldenModel {\n  const char* name;\n  const uint8_t* float_section;\n"
                  "  uint32_t float_bytes;\n  const uint8_t* int8_section;\n  uint32_t int8_bytes;\n"
                  "  const float* torch_actions;\n  const uint32_t* float_action_bits;\n"
                  "  const uint32_t* int8_action_bits;\n};\n\n");
  std::fprintf(f, "constexpr uint32_t kCnnGoldenModelCount = %zu;\n", models.size());
  std::fprintf(f, "const CnnGoldenModel kCnnGoldenModels[kCnnGoldenModelCount] = {\n");
  for (size_t k = 0; k < models.size(); ++k) {
    const std::string p = "kCnnGolden" + std::to_string(k);
    std::fprintf(f, "  {\"%s\", %sFloatSection, sizeof(%sFloatSection), %sInt8Section, sizeof(%sInt8Section),\n"
                    "   %sTorchActions, %sFloatActionBits, %sInt8ActionBits},\n",
                 models[k].name.c_str(), p.c_str(), p.c_str(), p.c_str(), p.c_str(), p.c_str(), p.c_str(),
                 p.c_str());
  }
  std::fprintf(f, "};\n\n}  // namespace gpsplace\n");
  return std::fclose(f) == 0 ? 0 : 1;
}
