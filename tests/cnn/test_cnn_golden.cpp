// Golden tests of the CNN policy: the runtime's float forward pass against libtorch on the same
// weights and inputs, the int8 runtime against the host integer reference (bit for bit), and
// the int8 policy's action error against float.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "cnn/cnn_export.hpp"
#include "cnn/cnn_float_reference.hpp"
#include "cnn/cnn_int8_reference.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn/int8_action_error.hpp"
#include "cnn/policy_net.hpp"
#include "cnn_test_util.hpp"

namespace gpsplace::cnn::test {
namespace {

struct Case {
  const char* name;
  CnnArchitecture arch;
  size_t samples;
  float softmax_gain = 0.0f;  // soft-argmax: beta set before the test (libtorch starts at 1)
  uint32_t head_bits = 8;     // 16: the int8 blob has a 16-bit head (kCnnFormatInt8Head16)
};

std::vector<float> runtime_actions(const RuntimeModel& rt, const CnnArchitecture& a,
                                   const std::vector<uint8_t>& images,
                                   const std::vector<float>& joints, size_t count) {
  std::vector<float> out(count * a.action_dim);
  for (size_t s = 0; s < count; ++s) {
    EXPECT_EQ(rt.infer(images.data() + s * a.image_bytes(), joints.data() + s * a.joint_dim,
                       out.data() + s * a.action_dim),
              CnnStatus::kOk);
  }
  return out;
}

// Random calibration observations and the normalisation fitted on them.
struct CalibrationBatch {
  std::vector<uint8_t> images;
  std::vector<float> joints;
  ObservationNormalisation norm;
};
CalibrationBatch calibration_batch(const CnnArchitecture& a, size_t samples, uint64_t seed) {
  CalibrationBatch b;
  b.images = random_images(a, samples, seed);
  b.joints = random_joints(a, samples, seed + 1);
  b.norm = fit_observation_normalisation(a, b.images.data(), b.joints.data(), samples, ImageNormalisation::kPerChannel);
  return b;
}

// The exported int8 model's runtime actions, after checking they equal the integer reference's
// bit for bit on every sample.
std::vector<float> int8_runtime_actions_matching_reference(const CnnInt8Model& q, const CnnArchitecture& a,
                                                           const CalibrationBatch& b, size_t samples) {
  std::string error;
  const RuntimeModel rt_q(export_cnn_section_int8(q, &error), export_observation_normalisation_section(b.norm));
  EXPECT_EQ(rt_q.status, CnnStatus::kOk) << cnn_status_name(rt_q.status) << " " << error;
  if (rt_q.status != CnnStatus::kOk) return {};
  const std::vector<float> actions = runtime_actions(rt_q, a, b.images, b.joints, samples);
  for (size_t s = 0; s < samples; ++s) {
    const CnnInt8Activations r =
        cnn_int8_reference(q, b.norm, b.images.data() + s * a.image_bytes(), b.joints.data() + s * a.joint_dim);
    EXPECT_EQ(std::memcmp(r.action.data(), actions.data() + s * a.action_dim, a.action_dim * sizeof(float)), 0)
        << "sample " << s;
  }
  return actions;
}

class CnnGolden : public ::testing::TestWithParam<Case> {};

TEST_P(CnnGolden, FloatRuntimeMatchesLibtorchAndInt8MatchesIntegerReference) {
  const Case c = GetParam();
  const CnnArchitecture& a = c.arch;
  CnnPolicyNet net(a, 42);
  if (a.soft_argmax) {
    CnnFloatWeights w = net.weights();
    w.softmax_gain = {c.softmax_gain};
    ASSERT_TRUE(net.set_weights(w));
  }
  const std::vector<uint8_t> images = random_images(a, c.samples, 7);
  const std::vector<float> joints = random_joints(a, c.samples, 8);
  const ObservationNormalisation norm = fit_observation_normalisation(
      a, images.data(), joints.data(), c.samples, ImageNormalisation::kPerChannel);
  net.set_normalisation(norm);
  const std::vector<float> torch_actions = net.forward(images.data(), joints.data(), c.samples);
  const CnnFloatWeights weights = net.weights();

  // Float: runtime vs libtorch within 1e-5 of the output's magnitude.
  const RuntimeModel rt_f(export_cnn_section_float32(weights),
                          export_observation_normalisation_section(norm));
  ASSERT_EQ(rt_f.status, CnnStatus::kOk);
  const std::vector<float> float_actions = runtime_actions(rt_f, a, images, joints, c.samples);
  EXPECT_LE(relative_error(float_actions, torch_actions), 1e-5) << c.name;
  // The host float reference (used for calibration) agrees with libtorch too.
  const CnnFloatActivations ref = cnn_float_reference(weights, norm, images.data(), joints.data());
  const std::vector<float> torch0(torch_actions.begin(), torch_actions.begin() + a.action_dim);
  EXPECT_LE(relative_error(ref.action, torch0), 1e-5) << c.name;

  // Int8: runtime bit-identical to the integer reference.
  CnnInt8Model q;
  std::string error;
  QuantisationOptions options;
  options.head_bits = c.head_bits;
  ASSERT_TRUE(quantise_cnn(weights, norm, images.data(), joints.data(), c.samples, &q, &error, options))
      << error;
  const RuntimeModel rt_q(export_cnn_section_int8(q, &error),
                          export_observation_normalisation_section(norm));
  ASSERT_EQ(rt_q.status, CnnStatus::kOk) << cnn_status_name(rt_q.status);
  EXPECT_EQ(rt_q.view.format, c.head_bits == 16 ? CnnNumericFormat::kInt8Head16 : CnnNumericFormat::kInt8);
  const std::vector<float> int8_actions = runtime_actions(rt_q, a, images, joints, c.samples);
  for (size_t s = 0; s < c.samples; ++s) {
    const CnnInt8Activations r = cnn_int8_reference(q, norm, images.data() + s * a.image_bytes(),
                                                    joints.data() + s * a.joint_dim);
    ASSERT_EQ(std::memcmp(r.action.data(), int8_actions.data() + s * a.action_dim,
                          a.action_dim * sizeof(float)),
              0)
        << c.name << " sample " << s;
  }
  // Int8 vs float: the stated bound is 5% of the action magnitude (observed: see the log).
  const double q_err = relative_error(int8_actions, torch_actions);
  std::printf("[%s] float vs libtorch %.3g, int8 vs float %.3g (relative to max |action| %.3g)\n",
              c.name, relative_error(float_actions, torch_actions), q_err,
              *std::max_element(torch_actions.begin(), torch_actions.end(),
                                [](float x, float y) { return std::fabs(x) < std::fabs(y); }));
  EXPECT_LE(q_err, 0.05) << c.name;
}

// Weight decay can leave a channel with (almost) no weights: at s_w = max|w| / 127 its bias
// would not fit int32 or its requantisation multiplier would underflow. The quantiser raises
// that channel's scale instead of failing,
// and the int8 network still matches its integer reference and stays near float.
TEST(CnnQuantise, AChannelWithVanishedWeightsAndABiasStillQuantises) {
  const CnnArchitecture a = small_architecture(32, false, 26);
  CnnPolicyNet net(a, 5);
  const size_t samples = 6;
  const CalibrationBatch b = calibration_batch(a, samples, 3);
  CnnFloatWeights weights = net.weights();
  const size_t conv1_row = weights.conv1_weight.size() / a.conv1_channels;
  for (size_t k = 0; k < conv1_row; ++k) weights.conv1_weight[k] *= 1e-12f;  // channel 0
  weights.conv1_bias[0] = 0.3f;
  const size_t fc2_row = weights.fc2_weight.size() / a.fc2_outputs;
  for (size_t k = 0; k < fc2_row; ++k) weights.fc2_weight[fc2_row + k] *= 1e-12f;  // output 1
  weights.fc2_bias[1] = 0.2f;
  const size_t conv2_row = weights.conv2_weight.size() / a.conv2_channels;
  for (size_t k = 0; k < conv2_row; ++k) weights.conv2_weight[k] *= 1e-30f;  // channel 0: s_in s_w / s_out < 2^-32
  weights.conv2_bias[0] = 0.0f;
  CnnInt8Model q;
  std::string error;
  ASSERT_TRUE(quantise_cnn(weights, b.norm, b.images.data(), b.joints.data(), samples, &q, &error)) << error;
  for (int32_t bias : {q.conv1.bias[0], q.fc2.bias[1]}) EXPECT_LT(std::abs(static_cast<double>(bias)), 2147483647.0);
  const RuntimeModel rt_f(export_cnn_section_float32(weights), export_observation_normalisation_section(b.norm));
  ASSERT_EQ(rt_f.status, CnnStatus::kOk);
  const std::vector<float> float_actions = runtime_actions(rt_f, a, b.images, b.joints, samples);
  const std::vector<float> int8_actions = int8_runtime_actions_matching_reference(q, a, b, samples);
  ASSERT_EQ(int8_actions.size(), float_actions.size());
  EXPECT_LE(relative_error(int8_actions, float_actions), 0.05);
}

// QuantisationOptions::fc2_channel_scales: FC2's channels requantised at their own scales and
// FC3's columns folded. Nothing changes for the runtime, which still matches the integer
// reference bit for bit; with a few FC2 units 30 times larger than the rest, the per-channel
// model's FC2 output and action are closer to float than the per-tensor model's.
TEST(CnnQuantise, PerChannelFc2ScalesMatchTheReferenceAndResolveTheSmallUnits) {
  const CnnArchitecture a = soft_argmax_architecture(16, true, 0);
  CnnPolicyNet net(a, 11);
  const size_t samples = 8;
  const CalibrationBatch b = calibration_batch(a, samples, 12);
  CnnFloatWeights weights = net.weights();
  const size_t fc2_row = weights.fc2_weight.size() / a.fc2_outputs;
  for (size_t c = 0; c < 3; ++c) {  // three loud units
    for (size_t k = 0; k < fc2_row; ++k) weights.fc2_weight[c * fc2_row + k] *= 30.0f;
    weights.fc2_bias[c] = std::fabs(weights.fc2_bias[c]) * 30.0f + 1.0f;
  }
  // and one that weight decay has switched off: weights ~1e-12, a negative bias, output 0
  const size_t dead = 7;
  for (size_t k = 0; k < fc2_row; ++k) weights.fc2_weight[dead * fc2_row + k] *= 1e-12f;
  weights.fc2_bias[dead] = -0.5f;
  std::string error;
  CnnInt8Model per_tensor, per_channel;
  ASSERT_TRUE(quantise_cnn(weights, b.norm, b.images.data(), b.joints.data(), samples, &per_tensor, &error)) << error;
  QuantisationOptions options;
  options.fc2_channel_scales = true;
  ASSERT_TRUE(
      quantise_cnn(weights, b.norm, b.images.data(), b.joints.data(), samples, &per_channel, &error, options))
      << error;
  EXPECT_TRUE(per_tensor.fc2_channel_scale.empty());
  ASSERT_EQ(per_channel.fc2_channel_scale.size(), a.fc2_outputs);
  for (float s : per_channel.fc2_channel_scale) EXPECT_LE(s, per_channel.tensors[kCnnQuantFc2Out].scale);
  EXPECT_LT(per_channel.fc2_channel_scale[5], 0.5f * per_channel.tensors[kCnnQuantFc2Out].scale);
  EXPECT_EQ(per_channel.fc2_channel_scale[dead], per_channel.tensors[kCnnQuantFc2Out].scale / 256.0f);
  EXPECT_EQ(int8_runtime_actions_matching_reference(per_channel, a, b, samples).size(), samples * a.action_dim);
  const Int8ActionError e_tensor =
      int8_action_error(weights, per_tensor, b.norm, b.images.data(), b.joints.data(), samples);
  const Int8ActionError e_channel =
      int8_action_error(weights, per_channel, b.norm, b.images.data(), b.joints.data(), samples);
  // (the loud units keep their error, and the concat's rounding reaches FC2 through them)
  EXPECT_LT(e_channel.fc2_rms, 0.9 * e_tensor.fc2_rms) << e_tensor.fc2_rms << " vs " << e_channel.fc2_rms;
  EXPECT_LT(e_channel.rms_rad, e_tensor.rms_rad) << e_tensor.rms_rad << " vs " << e_channel.rms_rad;
  EXPECT_EQ(e_channel.concat_rms, e_tensor.concat_rms);  // upstream of FC2 nothing changed
}

// The 16-bit head (QuantisationOptions::head_bits = 16): on observations whose joint inputs have
// exploration outliers — one wrist velocity 15 standard deviations out in a few samples, which
// sets the 8-bit concat's range — the 16-bit head's concat error and action error are well below
// the 8-bit head's, and its runtime still matches the integer reference bit for bit. What stays
// of the concat's error is the int8 image path's, in the feature points (measured when written:
// concat RMS 0.0202 -> 0.0033, action 0.0050 -> 0.0014 rad).
TEST(CnnQuantise, SixteenBitHeadResolvesTheConcatThatJointOutliersCoarsen) {
  const CnnArchitecture a = soft_argmax_architecture(16, true, 0);
  CnnPolicyNet net(a, 21);
  const size_t samples = 12;
  CalibrationBatch b = calibration_batch(a, samples, 22);
  CnnFloatWeights weights = net.weights();
  weights.softmax_gain = {5.0f};
  // Outliers after the normalisation was fitted: the network reads them 15 std out.
  for (size_t s = 0; s < samples; s += 4) {
    const size_t k = a.joint_dim - 1;
    b.joints[s * a.joint_dim + k] = b.norm.joint_mean[k] + 15.0f * b.norm.joint_std[k];
  }
  std::string error;
  CnnInt8Model head8, head16;
  ASSERT_TRUE(quantise_cnn(weights, b.norm, b.images.data(), b.joints.data(), samples, &head8, &error)) << error;
  QuantisationOptions options;
  options.head_bits = 16;
  ASSERT_TRUE(quantise_cnn(weights, b.norm, b.images.data(), b.joints.data(), samples, &head16, &error, options))
      << error;
  EXPECT_EQ(head16.head_bits, 16u);
  EXPECT_EQ(head16.tensors[kCnnQuantConcat].zero_point, 0);
  EXPECT_EQ(head16.tensors[kCnnQuantFc2Out].zero_point, 0);
  EXPECT_EQ(head16.tensors[kCnnQuantFeaturePoints].scale, head16.tensors[kCnnQuantConcat].scale);
  // 255 steps over the 8-bit range, 2 * 32767 over the 16-bit one (symmetric, so the step is
  // finer by 128 to 257 times).
  EXPECT_LT(head16.tensors[kCnnQuantConcat].scale, head8.tensors[kCnnQuantConcat].scale / 100.0f);
  EXPECT_EQ(int8_runtime_actions_matching_reference(head16, a, b, samples).size(), samples * a.action_dim);
  const Int8ActionError e8 = int8_action_error(weights, head8, b.norm, b.images.data(), b.joints.data(), samples);
  const Int8ActionError e16 = int8_action_error(weights, head16, b.norm, b.images.data(), b.joints.data(), samples);
  std::printf("8-bit head: concat %.3g, action %.3g rad; 16-bit head: concat %.3g, action %.3g rad\n",
              e8.concat_rms, e8.rms_rad, e16.concat_rms, e16.rms_rad);
  EXPECT_LT(e16.concat_rms, 0.25 * e8.concat_rms);
  EXPECT_LT(e16.rms_rad, 0.5 * e8.rms_rad);
}

// A 16-bit head needs its concat computed at 16 bits: flattened features without FC1 are the
// int8 map itself, so the quantiser refuses, as it refuses other bit counts and the per-channel
// FC2 scales with it.
TEST(CnnQuantise, SixteenBitHeadRefusesWhatItCannotRepresent) {
  std::string error;
  CnnInt8Model q;
  QuantisationOptions options;
  options.head_bits = 16;
  {
    const CnnArchitecture a = small_architecture(16, true, 0);
    const CalibrationBatch b = calibration_batch(a, 2, 31);
    CnnPolicyNet net(a, 32);
    EXPECT_FALSE(quantise_cnn(net.weights(), b.norm, b.images.data(), b.joints.data(), 2, &q, &error, options));
    EXPECT_NE(error.find("needs FC1 or soft-argmax"), std::string::npos) << error;
  }
  const CnnArchitecture a = small_architecture(16, true, 26);
  const CalibrationBatch b = calibration_batch(a, 2, 33);
  CnnPolicyNet net(a, 34);
  options.fc2_channel_scales = true;
  EXPECT_FALSE(quantise_cnn(net.weights(), b.norm, b.images.data(), b.joints.data(), 2, &q, &error, options));
  EXPECT_NE(error.find("per-channel"), std::string::npos) << error;
  options.fc2_channel_scales = false;
  options.head_bits = 12;
  EXPECT_FALSE(quantise_cnn(net.weights(), b.norm, b.images.data(), b.joints.data(), 2, &q, &error, options));
  EXPECT_NE(error.find("head_bits"), std::string::npos) << error;
}

INSTANTIATE_TEST_SUITE_P(
    Architectures, CnnGolden,
    ::testing::Values(Case{"TableI_32", small_architecture(32, false, 26), 8},
                      Case{"IVA3_32", small_architecture(32, true, 15), 8},
                      Case{"NoFc1_16", small_architecture(16, true, 0), 8},
                      Case{"OddSide_15", small_architecture(15, true, 26), 4},
                      Case{"TableI_200", CnnArchitecture::table_i(), 2},
                      Case{"SoftArgmax_32", soft_argmax_architecture(32, false, 26), 8, 1.0f},
                      Case{"SoftArgmaxSharp_32", soft_argmax_architecture(32, false, 26), 8, 20.0f},
                      Case{"SoftArgmaxNoFc1_16", soft_argmax_architecture(16, true, 0), 8, 5.0f},
                      Case{"SoftArgmaxOdd_15", soft_argmax_architecture(15, true, 26), 4, 3.0f},
                      Case{"SoftArgmax_64", soft_argmax_architecture(64, false, 26), 4, 4.0f},
                      Case{"TableI_32_Head16", small_architecture(32, false, 26), 8, 0.0f, 16},
                      Case{"IVA3_32_Head16", small_architecture(32, true, 15), 8, 0.0f, 16},
                      Case{"SoftArgmax_32_Head16", soft_argmax_architecture(32, false, 26), 8, 1.0f, 16},
                      Case{"SoftArgmaxNoFc1_16_Head16", soft_argmax_architecture(16, true, 0), 8, 5.0f, 16},
                      Case{"TableI_200_Head16", CnnArchitecture::table_i(), 2, 0.0f, 16}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace gpsplace::cnn::test
