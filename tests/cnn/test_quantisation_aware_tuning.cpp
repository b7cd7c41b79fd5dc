// Quantisation-aware tuning: its rounded network predicts the integer reference's action gap,
// tuning lowers the real int8 action error (integer reference against the untuned float
// network), zero steps change nothing, unread FC2 columns stay zero, and unsupported models
// are refused with a status.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <string>
#include <vector>

#include "cnn/cnn_int8_reference.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn/int8_action_error.hpp"
#include "cnn/quantisation_aware_tuning.hpp"
#include "cnn_test_util.hpp"

namespace gpsplace::cnn::test {
namespace {

struct TuningCase {
  CnnFloatWeights weights;
  RandomBatch batch;
  size_t count = 0;
  QuantisationOptions options;
  CnnInt8Model model;
};

TuningCase tuning_case(const CnnArchitecture& a, size_t count, uint64_t seed, uint32_t head_bits) {
  TuningCase c;
  c.weights = random_weights(a, seed);
  c.batch = random_batch(a, count, seed + 1);
  c.count = count;
  c.options.head_bits = head_bits;
  std::string error;
  EXPECT_TRUE(quantise_cnn(c.weights, c.batch.normalisation, c.batch.images.data(), c.batch.joints.data(), count,
                           &c.model, &error, c.options))
      << error;
  return c;
}

QuantisationAwareTuningConfig tuning_config(size_t steps, size_t check_every, double learning_rate) {
  QuantisationAwareTuningConfig config;
  config.steps = steps;
  config.check_every = check_every;
  config.learning_rate = learning_rate;
  config.batch_size = 16;
  return config;
}

// tune_for_quantisation on the case's own network, model and observations; `checkpoints` only
// where asked for.
struct TunedCase {
  TuningStatus status = TuningStatus::kOk;
  CnnFloatWeights weights;
  QuantisationAwareTuningReport report;
  std::string error;
  std::vector<TuningCheckpoint> checkpoints;
};
TunedCase tune_case(const TuningCase& c, const QuantisationAwareTuningConfig& config, bool keep_checkpoints = false) {
  TunedCase t;
  t.status = tune_for_quantisation(c.weights, c.model, c.batch.normalisation, c.batch.images.data(),
                                   c.batch.joints.data(), c.count, config, &t.weights, &t.report, &t.error,
                                   keep_checkpoints ? &t.checkpoints : nullptr);
  return t;
}

Int8ActionError int8_error_of(const TuningCase& c, const CnnInt8Model& model) {
  return int8_action_error(c.weights, model, c.batch.normalisation, c.batch.images.data(), c.batch.joints.data(),
                           c.count);
}

// Tunes, re-quantises the tuned weights on the grids they were tuned on, and returns the int8 action
// error of the result against the untuned float network.
Int8ActionError tuned_int8_error(const TuningCase& c, size_t steps, QuantisationAwareTuningReport* report) {
  const TunedCase t = tune_case(c, tuning_config(steps, 25, 3e-5));
  EXPECT_EQ(t.status, TuningStatus::kOk) << t.error;
  *report = t.report;
  const CnnFloatWeights& tuned = t.weights;
  std::string error;
  CnnInt8Model requantised;
  QuantisationOptions on_grids = c.options;
  on_grids.activation_grids = c.model.tensors;  // the grids it was tuned on
  EXPECT_TRUE(quantise_cnn(tuned, c.batch.normalisation, c.batch.images.data(), c.batch.joints.data(), c.count,
                           &requantised, &error, on_grids))
      << error;
  return int8_error_of(c, requantised);
}

void expect_tuning_lowers_error(const CnnArchitecture& a, uint64_t seed, uint32_t head_bits) {
  const TuningCase c = tuning_case(a, 48, seed, head_bits);
  const Int8ActionError before = int8_error_of(c, c.model);
  QuantisationAwareTuningReport report;
  const Int8ActionError after = tuned_int8_error(c, 300, &report);
  // The rounded network stands in for the integer reference: its gap before tuning is the
  // reference's within a quarter (rounding ties, bias and softmax-table rounding differ).
  const double predicted_rms = std::sqrt(report.initial_mean_squared_gap);
  EXPECT_NEAR(predicted_rms, before.rms_rad, 0.25 * before.rms_rad);
  EXPECT_EQ(report.steps, 300u);
  EXPECT_LT(report.final_mean_squared_gap, 0.6 * report.initial_mean_squared_gap);
  EXPECT_GT(report.best_step, 0u);
  EXPECT_NEAR(std::sqrt(report.final_mean_squared_gap), after.rms_rad, 0.25 * after.rms_rad)
      << "the rounded network's gap after tuning against the integer reference's";
  EXPECT_LT(after.rms_rad, 0.75 * before.rms_rad)
      << "int8 action RMS error " << before.rms_rad << " -> " << after.rms_rad << " rad (float RMS "
      << before.float_rms_rad << ")";
}

// A random network with a 16-bit head is within 0.4 % of its float action already, and
// minibatch steps hop its weights across rounding boundaries: what comes back is never worse on
// the set than what went in, in the rounded network that is minimised.
TEST(QuantisationAwareTuning, ReturnsTheBestCheckedWeightsNeverWorseThanTheUntuned) {
  const TuningCase c = tuning_case(soft_argmax_architecture(16, false, 0), 48, 71, 16);
  const TunedCase t = tune_case(c, tuning_config(120, 40, 1e-4));
  ASSERT_EQ(t.status, TuningStatus::kOk) << t.error;
  const CnnFloatWeights& tuned = t.weights;
  const QuantisationAwareTuningReport& report = t.report;
  EXPECT_EQ(report.steps, 120u);
  EXPECT_LE(report.final_mean_squared_gap, report.initial_mean_squared_gap);
  EXPECT_EQ(report.best_step % 40, 0u);
  if (report.best_step == 0) {
    EXPECT_EQ(tuned.conv2_weight, c.weights.conv2_weight);
    EXPECT_EQ(report.final_mean_squared_gap, report.initial_mean_squared_gap);
  } else {
    EXPECT_NE(tuned.conv2_weight, c.weights.conv2_weight);
    EXPECT_LT(report.final_mean_squared_gap, report.initial_mean_squared_gap);
  }
}

// The checkpoints a caller may choose from: the untuned weights first, then every check in step
// order (the last step checked too when check_every does not divide the steps), each with the
// gap the report would give it; the returned weights are the smallest gap's, and asking for the
// checkpoints changes nothing else.
TEST(QuantisationAwareTuning, ReportsEveryCheckedSetOfWeights) {
  const TuningCase c = tuning_case(soft_argmax_architecture(16, false, 0), 48, 77, 8);
  const QuantisationAwareTuningConfig config = tuning_config(70, 30, 3e-5);
  const TunedCase plain = tune_case(c, config);
  ASSERT_EQ(plain.status, TuningStatus::kOk) << plain.error;
  const TunedCase kept = tune_case(c, config, true);
  ASSERT_EQ(kept.status, TuningStatus::kOk) << kept.error;
  const CnnFloatWeights& tuned = kept.weights;
  const QuantisationAwareTuningReport& report = kept.report;
  const std::vector<TuningCheckpoint>& checkpoints = kept.checkpoints;
  ASSERT_EQ(checkpoints.size(), 4u);
  const size_t steps[] = {0, 30, 60, 70};
  for (size_t i = 0; i < checkpoints.size(); ++i) EXPECT_EQ(checkpoints[i].step, steps[i]);
  EXPECT_EQ(checkpoints[0].weights.conv2_weight, c.weights.conv2_weight);
  EXPECT_EQ(checkpoints[0].mean_squared_gap, report.initial_mean_squared_gap);
  EXPECT_NE(checkpoints[3].weights.fc3_weight, c.weights.fc3_weight);
  const auto smallest = std::min_element(checkpoints.begin(), checkpoints.end(),
                                         [](const TuningCheckpoint& a, const TuningCheckpoint& b) {
                                           return a.mean_squared_gap < b.mean_squared_gap;
                                         });
  EXPECT_EQ(smallest->step, report.best_step);
  EXPECT_EQ(smallest->mean_squared_gap, report.final_mean_squared_gap);
  EXPECT_EQ(smallest->weights.fc3_weight, tuned.fc3_weight);
  EXPECT_EQ(tuned.fc3_weight, plain.weights.fc3_weight);
  EXPECT_EQ(report.best_step, plain.report.best_step);
}

TEST(QuantisationAwareTuning, LowersTheInt8ActionErrorOfASoftArgmaxNetworkAllInt8) {
  expect_tuning_lowers_error(soft_argmax_architecture(16, false, 0), 73, 8);
}

TEST(QuantisationAwareTuning, LowersTheInt8ActionErrorOfAFlattenedMapNetworkWithFc1) {
  expect_tuning_lowers_error(small_architecture(12, false, 26), 75, 8);
}

TEST(QuantisationAwareTuning, ZeroStepsReturnTheWeightsUnchanged) {
  const TuningCase c = tuning_case(soft_argmax_architecture(12, false, 0), 16, 77, 16);
  QuantisationAwareTuningConfig config;  // steps = 0
  const TunedCase t = tune_case(c, config);
  ASSERT_EQ(t.status, TuningStatus::kOk) << t.error;
  const CnnFloatWeights& tuned = t.weights;
  const QuantisationAwareTuningReport& report = t.report;
  EXPECT_EQ(report.steps, 0u);
  EXPECT_EQ(report.final_mean_squared_gap, report.initial_mean_squared_gap);
  EXPECT_EQ(tuned.conv1_weight, c.weights.conv1_weight);
  EXPECT_EQ(tuned.fc2_weight, c.weights.fc2_weight);
  EXPECT_EQ(tuned.fc3_bias, c.weights.fc3_bias);
  ASSERT_EQ(tuned.softmax_gain.size(), 1u);
  EXPECT_NEAR(tuned.softmax_gain[0], c.weights.softmax_gain[0], 1e-6f);
}

TEST(QuantisationAwareTuning, FC2ColumnsOfUnreadInputsStayZero) {
  TuningCase c = tuning_case(soft_argmax_architecture(12, false, 0), 24, 79, 16);
  const CnnArchitecture& a = c.weights.architecture;
  const size_t ncat = a.concat_inputs(), first_joint = ncat - a.joint_dim;
  for (size_t o = 0; o < a.fc2_outputs; ++o) {
    for (size_t j = first_joint; j < first_joint + 6; ++j) c.weights.fc2_weight[o * ncat + j] = 0.0f;
  }
  std::string error;
  ASSERT_TRUE(quantise_cnn(c.weights, c.batch.normalisation, c.batch.images.data(), c.batch.joints.data(), c.count,
                           &c.model, &error, c.options));
  QuantisationAwareTuningConfig config;
  config.steps = 50;
  config.learning_rate = 3e-5;
  const TunedCase t = tune_case(c, config);
  ASSERT_EQ(t.status, TuningStatus::kOk) << t.error;
  const CnnFloatWeights& tuned = t.weights;
  size_t moved = 0;
  for (size_t o = 0; o < a.fc2_outputs; ++o) {
    for (size_t j = 0; j < ncat; ++j) {
      const bool unread = j >= first_joint && j < first_joint + 6;
      if (unread) {
        EXPECT_EQ(tuned.fc2_weight[o * ncat + j], 0.0f) << "unit " << o << " input " << j;
      } else if (tuned.fc2_weight[o * ncat + j] != c.weights.fc2_weight[o * ncat + j]) {
        ++moved;
      }
    }
  }
  EXPECT_GT(moved, 0u);  // the read columns were tuned
}

TEST(QuantisationAwareTuning, RefusesWhatItCannotTuneWithAStatus) {
  const TuningCase c = tuning_case(soft_argmax_architecture(12, false, 0), 8, 81, 8);
  QuantisationAwareTuningConfig config;
  config.steps = 5;
  CnnFloatWeights tuned;
  tuned.fc3_bias = {42.0f};
  std::string error;
  EXPECT_EQ(tune_for_quantisation(c.weights, c.model, c.batch.normalisation, nullptr, nullptr, 0, config, &tuned,
                                  nullptr, &error),
            TuningStatus::kEmptySet);
  CnnInt8Model per_channel = c.model;
  per_channel.fc2_channel_scale.assign(c.weights.architecture.fc2_outputs, 0.01f);
  error.clear();
  EXPECT_EQ(tune_for_quantisation(c.weights, per_channel, c.batch.normalisation, c.batch.images.data(),
                                  c.batch.joints.data(), c.count, config, &tuned, nullptr, &error),
            TuningStatus::kUnsupported);
  EXPECT_NE(error.find("per-channel FC2"), std::string::npos) << error;
  CnnInt8Model other = c.model;
  other.architecture.fc2_outputs += 1;
  EXPECT_EQ(tune_for_quantisation(c.weights, other, c.batch.normalisation, c.batch.images.data(),
                                  c.batch.joints.data(), c.count, config, &tuned, nullptr, &error),
            TuningStatus::kUnsupported);
  EXPECT_EQ(tuned.fc3_bias, std::vector<float>{42.0f});  // untouched on every refusal
}

// QuantisationOptions::activation_grids: the given grids are used where they keep every
// multiplier below 1; a grid too fine for its layer falls back to the calibrated one.
TEST(QuantisationAwareTuning, GivenActivationGridsAreUsedWhereTheyFit) {
  const TuningCase c = tuning_case(soft_argmax_architecture(12, false, 0), 16, 83, 16);
  TensorQuantisation grids[kCnnQuantTensorCount];
  std::copy(std::begin(c.model.tensors), std::end(c.model.tensors), grids);
  grids[kCnnQuantConv1Out].scale *= 1.5f;
  grids[kCnnQuantConv1Out].zero_point = -100;
  grids[kCnnQuantFc2Out].scale *= 1e-6f;  // far below s_cat * s_w: multipliers would pass 1
  QuantisationOptions options = c.options;
  options.activation_grids = grids;
  CnnInt8Model m;
  std::string error;
  ASSERT_TRUE(quantise_cnn(c.weights, c.batch.normalisation, c.batch.images.data(), c.batch.joints.data(), c.count,
                           &m, &error, options))
      << error;
  EXPECT_EQ(m.tensors[kCnnQuantConv1Out].scale, grids[kCnnQuantConv1Out].scale);
  EXPECT_EQ(m.tensors[kCnnQuantConv1Out].zero_point, -100);
  EXPECT_EQ(m.tensors[kCnnQuantInput].scale, c.model.tensors[kCnnQuantInput].scale);
  EXPECT_EQ(m.tensors[kCnnQuantFc2Out].scale, c.model.tensors[kCnnQuantFc2Out].scale);  // the calibrated one
  for (int32_t multiplier : m.fc2.multiplier) EXPECT_GE(multiplier, 1 << 30);
}

// What tuning minimises is what the export computes: the rounded network of a quantised model
// against the integer reference, action by action, within a few thousandths of the float
// action's RMS (rounding ties, the biases' int32 step, the softmax table).
TEST(QuantisationAwareTuning, TheRoundedNetworkMatchesTheIntegerReference) {
  for (uint32_t head : {8u, 16u}) {
    const TuningCase c = tuning_case(soft_argmax_architecture(16, false, 0), 24, 85, head);
    const CnnArchitecture& a = c.weights.architecture;
    const std::vector<float> rounded = rounded_network_actions(c.weights, c.model, c.batch.normalisation,
                                                               c.batch.images.data(), c.batch.joints.data(), c.count);
    ASSERT_EQ(rounded.size(), c.count * a.action_dim);
    double squared = 0.0, float_squared = 0.0;
    for (size_t i = 0; i < c.count; ++i) {
      const CnnInt8Activations r = cnn_int8_reference(c.model, c.batch.normalisation,
                                                      c.batch.images.data() + i * a.image_bytes(),
                                                      c.batch.joints.data() + i * a.joint_dim);
      for (size_t k = 0; k < a.action_dim; ++k) {
        squared += std::pow(r.action[k] - rounded[i * a.action_dim + k], 2);
        float_squared += std::pow(r.action[k], 2);
      }
    }
    EXPECT_LT(std::sqrt(squared), 0.003 * std::sqrt(float_squared)) << "head bits " << head;
    // and it is not the float network: quantisation moves the action by more than that
    EXPECT_GT(int8_error_of(c, c.model).rms_rad, 0.003 * int8_error_of(c, c.model).float_rms_rad);
  }
}

}  // namespace
}  // namespace gpsplace::cnn::test
