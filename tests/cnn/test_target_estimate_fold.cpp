// A target estimate (architecture.target_outputs > 0, cnn.robot_input: target_relative): the
// network estimates the target p̂ = T f + t from its image features and reads the object's
// points against x*(p̂). The libtorch network, the folded plain network
// (target_estimate_fold.hpp) in the host reference and in the runtime compute the same actions,
// with and without the features into FC2 and with a linear skip; the relative inputs depend on
// the points and the estimate only through x − x*(p̂); the unfolded network is refused by the
// exporter and the quantiser; set_weights checks the new fields; the pose term trains the
// network's own estimate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "cnn/cnn_export.hpp"
#include "cnn/cnn_float_reference.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn/policy_net.hpp"
#include "cnn/policy_trainer.hpp"
#include "cnn/target_estimate_fold.hpp"
#include "cnn_test_util.hpp"

namespace gpsplace::cnn::test {
namespace {

constexpr uint32_t kJoints = 12, kPointInputs = 9, kTargetOutputs = 2;

// Soft-argmax features, no FC1, J = 12 + 9 + 3 with inputs 12..20 relative (three points).
CnnArchitecture estimate_architecture(bool image_to_fc2, bool linear_skip) {
  CnnArchitecture a = soft_argmax_architecture(16, false, 0);
  a.joint_dim = kJoints + kPointInputs + 3;
  a.target_outputs = kTargetOutputs;
  a.image_to_fc2 = image_to_fc2;
  a.linear_skip = linear_skip;
  return a;
}

// x*_j = M_j p̂ + o_j on the point inputs: each point moves with p̂'s first two axes (x, y),
// scaled 0.1 m per unit, from its own offset.
CnnPolicyNet estimate_net(const CnnArchitecture& a, uint64_t seed) {
  CnnPolicyNet net(a, seed);
  CnnFloatWeights w = net.weights();
  EXPECT_EQ(w.target_weight.size(), kTargetOutputs * a.image_feature_count());
  EXPECT_EQ(w.target_points_map.size(), a.joint_dim * kTargetOutputs);
  std::mt19937_64 rng(seed);
  w.target_weight = random_vector(w.target_weight.size(), 0.5f, &rng);
  w.target_bias = random_vector(kTargetOutputs, 0.3f, &rng);
  if (a.linear_skip) w.skip_weight = random_vector(w.skip_weight.size(), 0.3f, &rng);
  for (uint32_t j = kJoints; j < kJoints + kPointInputs; ++j) {
    w.relative_input[j] = 1.0f;
    const uint32_t axis = (j - kJoints) % 3;
    if (axis < kTargetOutputs) w.target_points_map[j * kTargetOutputs + axis] = 0.1f;
    w.target_points_offset[j] = 0.5f - 0.05f * static_cast<float>(j - kJoints);
  }
  EXPECT_TRUE(net.set_weights(w));
  return net;
}

TEST(TargetEstimate, TheFoldedNetworkIsTheSameFunctionInTheRuntime) {
  for (const bool image_to_fc2 : {false, true}) {
    for (const bool skip : {false, true}) {
      const std::string name = std::string(image_to_fc2 ? "features into FC2" : "robot inputs only") +
                               (skip ? ", linear skip" : "");
      const CnnArchitecture a = estimate_architecture(image_to_fc2, skip);
      EXPECT_EQ(a.fc2_inputs(), image_to_fc2 ? a.concat_inputs() : a.joint_dim) << name;
      CnnPolicyNet net = estimate_net(a, 21);
      const size_t count = 8, A = a.action_dim;
      const RandomBatch batch = random_batch(a, count, 22);
      const std::vector<uint8_t>& images = batch.images;
      const std::vector<float>& joints = batch.joints;
      const ObservationNormalisation& norm = batch.normalisation;
      net.set_normalisation(norm);
      const std::vector<float> torch_actions = net.forward(images.data(), joints.data(), count);

      // The estimate is in the function: moving it by one unit (x* by 0.1 m) moves the actions.
      const CnnFloatWeights w = net.weights();
      CnnFloatWeights shifted = w;
      for (float& t : shifted.target_bias) t += 1.0f;
      CnnPolicyNet shifted_net(a, 21);
      ASSERT_TRUE(shifted_net.set_weights(shifted));
      shifted_net.set_normalisation(norm);
      EXPECT_GT(relative_error(shifted_net.forward(images.data(), joints.data(), count), torch_actions), 1e-2) << name;

      // Unfolded, the exporter and the quantiser refuse it (the blob has no such layer).
      EXPECT_TRUE(export_cnn_section_float32(w).empty()) << name;
      CnnInt8Model q;
      std::string error;
      EXPECT_FALSE(quantise_cnn(w, norm, images.data(), joints.data(), count, &q, &error)) << name;
      EXPECT_NE(error.find(skip ? "linear skip" : "target estimate"), std::string::npos) << error;

      const CnnFloatWeights folded = deployable_weights(w, norm);
      EXPECT_EQ(folded.architecture.target_outputs, 0u) << name;
      EXPECT_TRUE(folded.architecture.image_to_fc2) << name;
      EXPECT_FALSE(folded.architecture.linear_skip) << name;
      EXPECT_TRUE(folded.target_weight.empty() && folded.relative_input.empty()) << name;
      const RuntimeModel rt(export_cnn_section_float32(folded), export_observation_normalisation_section(norm));
      ASSERT_EQ(rt.status, CnnStatus::kOk) << cnn_status_name(rt.status) << " " << name;
      std::vector<float> runtime_actions(count * A);
      for (size_t s = 0; s < count; ++s) {
        ASSERT_EQ(rt.infer(images.data() + s * a.image_bytes(), joints.data() + s * a.joint_dim,
                           runtime_actions.data() + s * A),
                  CnnStatus::kOk);
        const CnnFloatActivations ref =
            cnn_float_reference(folded, norm, images.data() + s * a.image_bytes(), joints.data() + s * a.joint_dim);
        const std::vector<float> torch_s(torch_actions.begin() + s * A, torch_actions.begin() + (s + 1) * A);
        EXPECT_LE(relative_error(ref.action, torch_s), 1e-5) << name << " sample " << s;
      }
      EXPECT_LE(relative_error(runtime_actions, torch_actions), 1e-5) << name;
      // A folded network's int8 form quantises like any other.
      EXPECT_TRUE(quantise_cnn(folded, norm, images.data(), joints.data(), count, &q, &error)) << error;
    }
  }
}

// With T = 0 the estimate is t. Moving t by δ and every point input by M δ leaves the action as
// it is (the network sees x − x*(p̂) only); moving either alone does not.
TEST(TargetEstimate, RelativeInputsSeeThePointsOnlyAgainstTheEstimatedTarget) {
  const CnnArchitecture a = estimate_architecture(false, false);
  CnnPolicyNet net = estimate_net(a, 31);
  const size_t count = 6;
  const RandomBatch batch = random_batch(a, count, 32);
  const std::vector<uint8_t>& images = batch.images;
  const std::vector<float>& joints = batch.joints;
  net.set_normalisation(batch.normalisation);
  CnnFloatWeights w = net.weights();
  std::fill(w.target_weight.begin(), w.target_weight.end(), 0.0f);
  ASSERT_TRUE(net.set_weights(w));
  const std::vector<float> base = net.forward(images.data(), joints.data(), count);

  const float delta[kTargetOutputs] = {0.7f, -0.4f};
  std::vector<float> moved_joints = joints;
  for (size_t s = 0; s < count; ++s)
    for (uint32_t j = kJoints; j < kJoints + kPointInputs; ++j)
      for (uint32_t l = 0; l < kTargetOutputs; ++l)
        moved_joints[s * a.joint_dim + j] += w.target_points_map[j * kTargetOutputs + l] * delta[l];
  CnnFloatWeights moved = w;
  for (uint32_t l = 0; l < kTargetOutputs; ++l) moved.target_bias[l] += delta[l];

  EXPECT_GT(relative_error(net.forward(images.data(), moved_joints.data(), count), base), 1e-3);
  CnnPolicyNet moved_net(a, 31);
  ASSERT_TRUE(moved_net.set_weights(moved));
  moved_net.set_normalisation(net.normalisation());
  EXPECT_GT(relative_error(moved_net.forward(images.data(), joints.data(), count), base), 1e-3);
  EXPECT_LE(relative_error(moved_net.forward(images.data(), moved_joints.data(), count), base), 1e-5);
}

TEST(TargetEstimate, SetWeightsChecksTheEstimateAndTheNetworkKeepsItsNormalisation) {
  const CnnArchitecture a = estimate_architecture(false, false);
  CnnPolicyNet net = estimate_net(a, 41);
  const CnnFloatWeights w = net.weights();
  CnnFloatWeights bad = w;
  bad.target_weight.pop_back();
  EXPECT_FALSE(net.set_weights(bad));
  bad = w;
  bad.relative_input[0] = 0.5f;  // a flag, 0 or 1
  EXPECT_FALSE(net.set_weights(bad));
  bad = w;
  bad.target_points_map.clear();
  EXPECT_FALSE(net.set_weights(bad));
  bad = w;
  bad.architecture.image_to_fc2 = true;  // another network's FC2
  EXPECT_FALSE(net.set_weights(bad));
  EXPECT_EQ(net.weights().target_weight, w.target_weight);
  // The relative inputs' offsets depend on the joint mean: a re-normalisation would not keep
  // the function by rescaling FC2's columns, so it is refused.
  std::vector<float> mean(a.joint_dim, 0.1f), std_dev(a.joint_dim, 2.0f);
  EXPECT_FALSE(net.rescale_joint_normalisation(mean, std_dev));
  // A plain network refuses estimate fields.
  CnnPolicyNet plain(soft_argmax_architecture(16, false, 0), 41);
  CnnFloatWeights extra = plain.weights();
  extra.target_bias = {0.0f, 0.0f};
  EXPECT_FALSE(plain.set_weights(extra));
}

// With pose_outputs equal to the network's target_outputs the pose term trains the network's
// own T and t (exported), and the error on the labels drops well below the untrained one.
TEST(TargetEstimate, ThePoseTermTrainsTheNetworksOwnEstimate) {
  const CnnArchitecture a = estimate_architecture(false, false);
  CnnPolicyNet net = estimate_net(a, 51);
  const size_t count = 40, A = a.action_dim;
  PolicyTrainingSet set;
  set.count = count;
  set.images = random_images(a, count, 52);
  set.joint_info = random_joints(a, count, 53);
  set.target_action.assign(count * A, 0.0f);
  set.precision.assign(count * A * A, 0.0f);
  for (size_t n = 0; n < count; ++n)
    for (size_t i = 0; i < A; ++i) set.precision[(n * A + i) * A + i] = 1.0f;
  net.set_normalisation(fit_observation_normalisation(a, set.images.data(), set.joint_info.data(), count,
                                                      ImageNormalisation::kPerChannel));
  // Labels: a fixed linear function of the soft-argmax features is not known here, so label
  // each image by its blob's brightness-weighted centre, which the feature points can follow.
  PoseTrainingSet pose;
  pose.count = count;
  pose.outputs = kTargetOutputs;
  pose.images = set.images;
  pose.position.resize(count * kTargetOutputs);
  for (size_t s = 0; s < count; ++s) {
    double sx = 0, sy = 0, sw = 0;
    for (uint32_t y = 0; y < a.image_height; ++y)
      for (uint32_t x = 0; x < a.image_width; ++x) {
        const double v = pose.images[((s * a.image_height + y) * a.image_width + x) * a.image_channels];
        const double wgt = v > 150 ? v : 0.0;
        sx += wgt * x, sy += wgt * y, sw += wgt;
      }
    pose.position[s * 2] = static_cast<float>(2.0 * sx / std::max(sw, 1.0) / (a.image_width - 1) - 1.0);
    pose.position[s * 2 + 1] = static_cast<float>(2.0 * sy / std::max(sw, 1.0) / (a.image_height - 1) - 1.0);
  }
  PolicyTrainerConfig config;
  config.iterations = 300;
  config.batch_size = 20;
  config.learning_rate = 3e-3;
  config.pose_outputs = kTargetOutputs;
  config.pose_weight = 10.0;
  PolicyTrainer trainer(&net, config);
  const double untrained = trainer.pose_rms(pose);
  const std::vector<float> before = net.weights().target_weight;
  const PolicyTrainReport r = trainer.train(set, &pose);
  ASSERT_EQ(r.status, PolicyTrainStatus::kOk);
  EXPECT_NE(net.weights().target_weight, before);
  EXPECT_LT(trainer.pose_rms(pose), 0.5 * untrained);
  EXPECT_NEAR(r.pose_rms_error, trainer.pose_rms(pose), 1e-9);
}

}  // namespace
}  // namespace gpsplace::cnn::test
