// The mean of several networks' weights (cnn_weight_average.hpp): every array is the element-wise
// mean, constants the networks share stay themselves, and networks that do not match are refused
// with the array or architecture named and the output untouched.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cnn/cnn_weight_average.hpp"
#include "cnn_test_util.hpp"

namespace gpsplace::cnn::test {
namespace {

TEST(CnnWeightAverage, EveryArrayIsTheElementWiseMean) {
  const CnnArchitecture arch = soft_argmax_architecture(12, false, 8);
  std::vector<CnnFloatWeights> nets = {random_weights(arch, 1), random_weights(arch, 2), random_weights(arch, 3)};
  nets[0].softmax_gain = {1.0f};
  nets[1].softmax_gain = {2.0f};
  nets[2].softmax_gain = {6.0f};
  for (CnnFloatWeights& w : nets) w.relative_input = {1.0f, 0.0f, 1.0f};  // a shared constant
  CnnFloatWeights mean;
  std::string error;
  ASSERT_TRUE(average_cnn_weights(nets, &mean, &error)) << error;
  EXPECT_FLOAT_EQ(mean.softmax_gain[0], 3.0f);
  EXPECT_EQ(mean.relative_input, nets[0].relative_input);
  auto expect_mean = [&](const std::vector<float>& got, auto field) {
    ASSERT_EQ(got.size(), (nets[0].*field).size());
    ASSERT_FALSE(got.empty());
    for (size_t i = 0; i < got.size(); ++i) {
      const double want = (static_cast<double>((nets[0].*field)[i]) + (nets[1].*field)[i] + (nets[2].*field)[i]) / 3.0;
      ASSERT_NEAR(got[i], want, 1e-7) << i;
    }
  };
  expect_mean(mean.conv1_weight, &CnnFloatWeights::conv1_weight);
  expect_mean(mean.conv2_bias, &CnnFloatWeights::conv2_bias);
  expect_mean(mean.fc1_weight, &CnnFloatWeights::fc1_weight);
  expect_mean(mean.fc2_weight, &CnnFloatWeights::fc2_weight);
  expect_mean(mean.fc3_bias, &CnnFloatWeights::fc3_bias);
  EXPECT_EQ(mean.architecture.fc1_outputs, 8u);

  // One network is its own mean, bit for bit.
  CnnFloatWeights one;
  ASSERT_TRUE(average_cnn_weights({nets[1]}, &one, &error)) << error;
  EXPECT_EQ(one.fc2_weight, nets[1].fc2_weight);
  EXPECT_EQ(one.conv1_weight, nets[1].conv1_weight);
}

TEST(CnnWeightAverage, NetworksThatDoNotMatchAreRefusedByName) {
  const CnnArchitecture arch = small_architecture(12, false, 8);
  const CnnFloatWeights a = random_weights(arch, 1);
  CnnFloatWeights out = random_weights(arch, 9);
  const CnnFloatWeights before = out;
  std::string error;
  EXPECT_FALSE(average_cnn_weights({}, &out, &error));
  EXPECT_NE(error.find("no networks"), std::string::npos) << error;

  CnnFloatWeights short_fc2 = a;
  short_fc2.fc2_bias.pop_back();
  EXPECT_FALSE(average_cnn_weights({a, short_fc2}, &out, &error));
  EXPECT_NE(error.find("network 1: fc2_bias"), std::string::npos) << error;

  CnnFloatWeights other = random_weights(small_architecture(12, false, 6), 2);
  EXPECT_FALSE(average_cnn_weights({a, other}, &out, &error));
  EXPECT_NE(error.find("network 1: architecture"), std::string::npos) << error;
  EXPECT_EQ(out.fc2_weight, before.fc2_weight);  // untouched
}

}  // namespace
}  // namespace gpsplace::cnn::test
