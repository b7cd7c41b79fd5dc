// cnn.linear_skip: u = FC3(ReLU(FC2 c)) + S c. The libtorch network, the host float reference,
// and the folded plain network (linear_skip_fold.hpp) in the runtime compute the same actions;
// the int8 form of the folded network matches its integer reference bit for bit; a network with
// the skip is refused by the exporter and the quantiser until folded; the skip is trained,
// regularised and survives set_weights and a joint re-normalisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "cnn/cnn_export.hpp"
#include "cnn/cnn_float_reference.hpp"
#include "cnn/cnn_int8_reference.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn/linear_skip_fold.hpp"
#include "cnn/policy_net.hpp"
#include "cnn/policy_trainer.hpp"
#include "cnn_test_util.hpp"

namespace gpsplace::cnn::test {
namespace {

CnnArchitecture skip_architecture(bool soft_argmax, uint32_t fc1) {
  CnnArchitecture a = soft_argmax ? soft_argmax_architecture(16, false, fc1) : small_architecture(16, true, fc1);
  a.linear_skip = true;
  return a;
}

// A network with the skip whose S is far from zero (libtorch starts it at zero).
CnnPolicyNet net_with_random_skip(const CnnArchitecture& a, uint64_t seed) {
  CnnPolicyNet net(a, seed);
  CnnFloatWeights w = net.weights();
  std::mt19937_64 rng(seed);
  w.skip_weight = random_vector(w.skip_weight.size(), 0.4f, &rng);
  EXPECT_TRUE(net.set_weights(w));
  return net;
}

TEST(LinearSkip, StartsAtZeroAndTheFoldedNetworkIsTheSameFunctionInTheRuntime) {
  for (const bool soft_argmax : {true, false}) {
    const CnnArchitecture a = skip_architecture(soft_argmax, soft_argmax ? 0u : 15u);
    const char* name = soft_argmax ? "soft-argmax, no FC1" : "flattened map, FC1 15";
    const size_t A = a.action_dim, N = a.concat_inputs(), F2 = a.fc2_outputs;
    const CnnFloatWeights fresh = CnnPolicyNet(a, 3).weights();
    ASSERT_EQ(fresh.skip_weight.size(), A * N) << name;
    EXPECT_TRUE(std::all_of(fresh.skip_weight.begin(), fresh.skip_weight.end(), [](float v) { return v == 0.0f; }));
    // Zero S: the other layers start exactly as in the network without the skip.
    CnnArchitecture plain = a;
    plain.linear_skip = false;
    EXPECT_EQ(fresh.fc3_weight, CnnPolicyNet(plain, 3).weights().fc3_weight) << name;

    CnnPolicyNet net = net_with_random_skip(a, 5);
    const size_t count = 8;
    const RandomBatch batch = random_batch(a, count, 7);
    const std::vector<uint8_t>& images = batch.images;
    const std::vector<float>& joints = batch.joints;
    const ObservationNormalisation& norm = batch.normalisation;
    net.set_normalisation(norm);
    const std::vector<float> torch_actions = net.forward(images.data(), joints.data(), count);

    // The skip is in the function: without S the actions differ by a good part of their size.
    CnnFloatWeights w = net.weights();
    CnnFloatWeights no_skip = w;
    std::fill(no_skip.skip_weight.begin(), no_skip.skip_weight.end(), 0.0f);
    CnnPolicyNet zeroed(a, 5);
    ASSERT_TRUE(zeroed.set_weights(no_skip));
    zeroed.set_normalisation(norm);
    EXPECT_GT(relative_error(zeroed.forward(images.data(), joints.data(), count), torch_actions), 0.2) << name;

    // Unfolded, the exporter and the quantiser refuse it (the blob has no skip layer).
    EXPECT_TRUE(export_cnn_section_float32(w).empty()) << name;
    CnnInt8Model q;
    std::string error;
    EXPECT_FALSE(quantise_cnn(w, norm, images.data(), joints.data(), count, &q, &error)) << name;
    EXPECT_NE(error.find("linear skip"), std::string::npos) << error;

    const CnnFloatWeights folded = deployable_weights(w);
    EXPECT_FALSE(folded.architecture.linear_skip);
    EXPECT_TRUE(folded.skip_weight.empty());
    EXPECT_EQ(folded.architecture.fc2_outputs, F2 + 2 * A);
    EXPECT_EQ(folded.fc2_weight.size(), (F2 + 2 * A) * N);
    EXPECT_EQ(folded.fc3_weight.size(), A * (F2 + 2 * A));
    EXPECT_EQ(deployable_weights(folded).fc2_weight, folded.fc2_weight);  // a plain network stays as it is

    const RuntimeModel rt_f(export_cnn_section_float32(folded), export_observation_normalisation_section(norm));
    ASSERT_EQ(rt_f.status, CnnStatus::kOk) << cnn_status_name(rt_f.status);
    std::vector<float> runtime_actions(count * A), int8_actions(count * A);
    for (size_t s = 0; s < count; ++s) {
      ASSERT_EQ(rt_f.infer(images.data() + s * a.image_bytes(), joints.data() + s * a.joint_dim,
                           runtime_actions.data() + s * A),
                CnnStatus::kOk);
      const CnnFloatActivations unfolded_ref =
          cnn_float_reference(w, norm, images.data() + s * a.image_bytes(), joints.data() + s * a.joint_dim);
      const CnnFloatActivations folded_ref =
          cnn_float_reference(folded, norm, images.data() + s * a.image_bytes(), joints.data() + s * a.joint_dim);
      const std::vector<float> torch_s(torch_actions.begin() + s * A, torch_actions.begin() + (s + 1) * A);
      EXPECT_LE(relative_error(unfolded_ref.action, torch_s), 1e-5) << name << " sample " << s;
      EXPECT_LE(relative_error(folded_ref.action, torch_s), 1e-5) << name << " sample " << s;
    }
    EXPECT_LE(relative_error(runtime_actions, torch_actions), 1e-5) << name;

    // Int8 of the folded network: bit-identical to the integer reference, near float.
    ASSERT_TRUE(quantise_cnn(folded, norm, images.data(), joints.data(), count, &q, &error)) << error;
    const RuntimeModel rt_q(export_cnn_section_int8(q, &error), export_observation_normalisation_section(norm));
    ASSERT_EQ(rt_q.status, CnnStatus::kOk) << cnn_status_name(rt_q.status);
    for (size_t s = 0; s < count; ++s) {
      ASSERT_EQ(rt_q.infer(images.data() + s * a.image_bytes(), joints.data() + s * a.joint_dim,
                           int8_actions.data() + s * A),
                CnnStatus::kOk);
      const CnnInt8Activations r =
          cnn_int8_reference(q, norm, images.data() + s * a.image_bytes(), joints.data() + s * a.joint_dim);
      ASSERT_EQ(std::memcmp(r.action.data(), int8_actions.data() + s * A, A * sizeof(float)), 0) << name;
    }
    const double q_err = relative_error(int8_actions, torch_actions);
    std::printf("[linear skip, %s] int8 vs float %.3g of max |action|\n", name, q_err);
    EXPECT_LE(q_err, 0.05) << name;
  }
}

TEST(LinearSkip, SetWeightsChecksTheSkipAndARenormalisationKeepsTheFunction) {
  const CnnArchitecture a = skip_architecture(true, 0);
  CnnPolicyNet net = net_with_random_skip(a, 9);
  const CnnFloatWeights w = net.weights();
  CnnFloatWeights bad = w;
  bad.skip_weight.pop_back();
  EXPECT_FALSE(net.set_weights(bad));
  bad = w;
  bad.skip_weight.clear();
  bad.architecture.linear_skip = false;
  EXPECT_FALSE(net.set_weights(bad));  // the weights of a network without the skip
  EXPECT_EQ(net.weights().skip_weight, w.skip_weight);

  const size_t count = 5;
  const std::vector<uint8_t> images = random_images(a, count, 1);
  const std::vector<float> joints = random_joints(a, count, 2);
  const std::vector<float> before = net.forward(images.data(), joints.data(), count);
  std::vector<float> mean(a.joint_dim), std_dev(a.joint_dim);
  for (size_t k = 0; k < a.joint_dim; ++k) {
    mean[k] = 0.2f - 0.05f * static_cast<float>(k);
    std_dev[k] = 1.5f / (1.0f + 0.3f * static_cast<float>(k));
  }
  ASSERT_TRUE(net.rescale_joint_normalisation(mean, std_dev));
  const std::vector<float> after = net.forward(images.data(), joints.data(), count);
  for (size_t i = 0; i < before.size(); ++i) EXPECT_NEAR(after[i], before[i], 1e-5 * (1.0 + std::fabs(before[i])));
  EXPECT_NE(net.weights().skip_weight, w.skip_weight);  // S's joint columns were rescaled
}

// A target that is linear in the joints, u = 0.3 q − 0.2 qd. Adam trains S with the rest (it
// leaves zero and the fit ends far below the untrained error), and eq. 11's L2 term covers S.
TEST(LinearSkip, IsTrainedWithTheNetworkAndRegularised) {
  CnnArchitecture a = skip_architecture(true, 0);
  const size_t count = 60, A = a.action_dim;
  PolicyTrainingSet set;
  set.count = count;
  set.images = random_images(a, count, 11);
  set.joint_info = random_joints(a, count, 12);
  set.target_action.resize(count * A);
  for (size_t n = 0; n < count; ++n)
    for (size_t i = 0; i < A; ++i)
      set.target_action[n * A + i] =
          0.3f * set.joint_info[n * a.joint_dim + i] - 0.2f * set.joint_info[n * a.joint_dim + 6 + i];
  set.precision.assign(count * A * A, 0.0f);
  for (size_t n = 0; n < count; ++n)
    for (size_t i = 0; i < A; ++i) set.precision[(n * A + i) * A + i] = 1.0f;
  PolicyTrainerConfig config;
  config.iterations = 300;
  config.batch_size = 20;
  config.learning_rate = 3e-3;
  config.weight_decay = 0.0;
  CnnPolicyNet net(a, 13);
  net.set_normalisation(fit_observation_normalisation(a, set.images.data(), set.joint_info.data(), count,
                                                      ImageNormalisation::kPerChannel));
  const ActionRms untrained = action_rms(net, set, count);
  PolicyTrainer trainer(&net, config);
  const PolicyTrainReport r = trainer.train(set);
  ASSERT_EQ(r.status, PolicyTrainStatus::kOk);
  EXPECT_LT(r.action_rms_error, 0.1 * untrained.error);
  const CnnFloatWeights w = net.weights();
  EXPECT_TRUE(std::any_of(w.skip_weight.begin(), w.skip_weight.end(), [](float v) { return std::fabs(v) > 1e-2f; }));
  // λ Σ W² over conv1, conv2, FC2, FC3 and S (no FC1 here): the loss with λ = 0.01 less the
  // loss without.
  PolicyTrainerConfig decayed = config;
  decayed.weight_decay = 0.01;
  const PolicyTrainer with_l2(&net, decayed);
  double l2 = 0.0;
  for (const std::vector<float>* t : {&w.conv1_weight, &w.conv2_weight, &w.fc2_weight, &w.fc3_weight, &w.skip_weight})
    for (float v : *t) l2 += double(v) * v;
  EXPECT_NEAR(with_l2.loss(set) - trainer.loss(set), 0.01 * l2, 1e-4 * l2);
}

}  // namespace
}  // namespace gpsplace::cnn::test
