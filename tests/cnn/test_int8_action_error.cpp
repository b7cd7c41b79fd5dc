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

}  // namespace
}  // namespace gpsplace::cnn::test
