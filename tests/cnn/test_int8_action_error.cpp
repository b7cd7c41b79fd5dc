// The int8-vs-float action error the trainer reports: small for a network quantised on the
// observations it is measured on, large when the quantised model is wrong, and the
// soft-argmax feature points' error within a few quantisation steps.
#include <gtest/gtest.h>

#include <string>

#include "cnn/cnn_quantise.hpp"
#include "cnn/int8_action_error.hpp"
#include "cnn_test_util.hpp"

namespace gpsplace::cnn::test {
namespace {

struct QuantisedNetwork {
  CnnFloatWeights weights;
  ObservationNormalisation norm;
  CnnInt8Model model;
  RandomBatch batch;
};

QuantisedNetwork quantised(const CnnArchitecture& a, size_t count, uint64_t seed) {
  QuantisedNetwork n;
  n.weights = random_weights(a, seed);
  n.batch = random_batch(a, count, seed + 1);
  n.norm = n.batch.normalisation;
  std::string error;
  EXPECT_TRUE(quantise_cnn(n.weights, n.norm, n.batch.images.data(), n.batch.joints.data(), count, &n.model, &error))
      << error;
  return n;
}

TEST(Int8ActionError, SmallForTheCalibratedNetworkAndLargeForAWrongModel) {
  const QuantisedNetwork n = quantised(small_architecture(12, false, 26), 16, 41);
  const Int8ActionError e = int8_action_error(n.weights, n.model, n.norm, n.batch.images.data(),
                                              n.batch.joints.data(), 16);
  EXPECT_EQ(e.samples, 16u);
  EXPECT_GT(e.float_rms_rad, 0.0);
  EXPECT_GT(e.rms_rad, 0.0);  // quantisation is lossy
  EXPECT_LT(e.rms_rad, 0.05 * e.float_rms_rad) << e.rms_rad << " vs " << e.float_rms_rad;
  EXPECT_GE(e.max_abs_rad, e.rms_rad);
  EXPECT_EQ(e.feature_point_rms, 0.0);  // no feature points in a flattened-map network
  // The intermediate tensors' errors: FC2's input within a few of its steps, FC2's output a
  // small part of its own RMS.
  const double concat_step = n.model.tensors[kCnnQuantConcat].scale;
  EXPECT_GT(e.concat_rms, 0.0);
  EXPECT_LT(e.concat_rms, 3.0 * concat_step) << "step " << concat_step;
  EXPECT_GT(e.fc2_float_rms, 0.0);
  EXPECT_GT(e.fc2_rms, 0.0);
  EXPECT_LT(e.fc2_rms, 0.1 * e.fc2_float_rms) << e.fc2_rms << " vs " << e.fc2_float_rms;

  CnnInt8Model wrong = n.model;
  wrong.fc3.output_scale[0] *= 2.0f;  // the first action component doubled
  const Int8ActionError w = int8_action_error(n.weights, wrong, n.norm, n.batch.images.data(),
                                              n.batch.joints.data(), 16);
  EXPECT_GT(w.rms_rad, 5.0 * e.rms_rad);
  EXPECT_EQ(int8_action_error(n.weights, n.model, n.norm, nullptr, nullptr, 0).samples, 0u);
}

TEST(Int8ActionError, FeaturePointsWithinAFewQuantisationSteps) {
  const QuantisedNetwork n = quantised(soft_argmax_architecture(12, false, 0), 16, 43);
  const Int8ActionError e = int8_action_error(n.weights, n.model, n.norm, n.batch.images.data(),
                                              n.batch.joints.data(), 16);
  const double step = n.model.tensors[kCnnQuantFeaturePoints].scale;
  EXPECT_GT(e.feature_point_rms, 0.0);
  EXPECT_LT(e.feature_point_rms, 3.0 * step) << "step " << step;
  EXPECT_LT(e.rms_rad, 0.05 * e.float_rms_rad) << e.rms_rad << " vs " << e.float_rms_rad;
}

TEST(CentralRange, HoldsTheCoveredShareBetweenItsQuantiles) {
  std::vector<float> v;
  for (int i = 100; i >= 0; --i) v.push_back(static_cast<float>(i));  // 0..100, reversed
  float lo = 0.0f, hi = 0.0f;
  central_range(v, 1.0, &lo, &hi);
  EXPECT_EQ(lo, 0.0f);
  EXPECT_EQ(hi, 100.0f);
  central_range(v, 0.9, &lo, &hi);  // 5 of 100 steps cut on each side
  EXPECT_EQ(lo, 5.0f);
  EXPECT_EQ(hi, 95.0f);
  std::vector<float> empty;
  central_range(empty, 0.9, &lo, &hi);
  EXPECT_GT(lo, hi);
}

// One exploration outlier (20 standard deviations of one joint input) sets the concat range of a
// network without FC1 under min/max calibration. Covering 99 % of the joint values instead cuts
// the concat step several-fold: every other observation's feature points and int8 action get
// closer to float.
TEST(Int8ActionError, AJointCoverageBelowOneSharpensTheConcatStepForTheOtherObservations) {
  const CnnArchitecture a = soft_argmax_architecture(12, false, 0);
  constexpr size_t count = 64;
  const CnnFloatWeights weights = random_weights(a, 47);
  RandomBatch batch = random_batch(a, count, 48);
  const ObservationNormalisation& norm = batch.normalisation;
  const size_t outlier = count - 1, component = 9;
  batch.joints[outlier * a.joint_dim + component] = norm.joint_mean[component] + 20.0f * norm.joint_std[component];
  std::string error;
  CnnInt8Model full, covered;
  ASSERT_TRUE(quantise_cnn(weights, norm, batch.images.data(), batch.joints.data(), count, &full, &error)) << error;
  QuantisationOptions options;
  options.joint_range_coverage = 0.99;
  ASSERT_TRUE(quantise_cnn(weights, norm, batch.images.data(), batch.joints.data(), count, &covered, &error, options))
      << error;
  const float full_step = full.tensors[kCnnQuantConcat].scale, covered_step = covered.tensors[kCnnQuantConcat].scale;
  EXPECT_LT(covered_step, full_step / 4.0f) << full_step << " vs " << covered_step;
  EXPECT_EQ(covered.tensors[kCnnQuantFeaturePoints].scale, covered_step);  // still one concat tensor
  const Int8ActionError e_full =
      int8_action_error(weights, full, norm, batch.images.data(), batch.joints.data(), count - 1);
  const Int8ActionError e_covered =
      int8_action_error(weights, covered, norm, batch.images.data(), batch.joints.data(), count - 1);
  // The feature points' error follows the step; the action's error here is mostly the random
  // weights' own quantisation (3 % of the action), so it falls less, but it falls.
  EXPECT_LT(e_covered.feature_point_rms, 0.5 * e_full.feature_point_rms);
  EXPECT_LT(e_covered.concat_rms, e_full.concat_rms);  // not halved: the 1 % cut off saturate
  EXPECT_LT(e_covered.rms_rad, e_full.rms_rad) << e_full.rms_rad << " vs " << e_covered.rms_rad;

  for (double bad : {0.0, 1.5, -0.5}) {
    options.joint_range_coverage = bad;
    CnnInt8Model untouched;
    error.clear();
    EXPECT_FALSE(quantise_cnn(weights, norm, batch.images.data(), batch.joints.data(), count, &untouched, &error,
                              options));
    EXPECT_NE(error.find("joint_range_coverage"), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace gpsplace::cnn::test
