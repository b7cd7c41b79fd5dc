// Unread robot inputs (CnnPolicyNet::set_unread_robot_inputs, cnn.unread_robot_inputs): the
// network's action does not depend on them in training, weights() holds their FC2 and skip
// columns at zero, and the exported network fed the raw inputs computes the same action in the
// runtime as the masked libtorch network.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "cnn/cnn_export.hpp"
#include "cnn/linear_skip_fold.hpp"
#include "cnn/policy_net.hpp"
#include "cnn_test_util.hpp"

namespace gpsplace::cnn::test {
namespace {

constexpr uint32_t kUnread = 6;  // the joint angles of a six-joint arm lead the robot inputs

std::vector<bool> leading_unread(const CnnArchitecture& a) {
  std::vector<bool> unread(a.joint_dim, false);
  for (uint32_t j = 0; j < kUnread; ++j) unread[j] = true;
  return unread;
}

TEST(UnreadRobotInputs, TheActionIgnoresThemAndTheExportedNetworkMatches) {
  for (const bool skip : {false, true}) {
    CnnArchitecture a = soft_argmax_architecture(16, false, 0);
    a.linear_skip = skip;
    CnnPolicyNet net(a, 61);
    if (skip) {  // a nonzero skip, so its columns matter
      CnnFloatWeights w = net.weights();
      std::mt19937_64 rng(62);
      w.skip_weight = random_vector(w.skip_weight.size(), 0.3f, &rng);
      ASSERT_TRUE(net.set_weights(w));
    }
    const size_t count = 8, A = a.action_dim;
    const RandomBatch batch = random_batch(a, count, 63);
    net.set_normalisation(batch.normalisation);
    const std::vector<float> reading_all = net.forward(batch.images.data(), batch.joints.data(), count);
    ASSERT_TRUE(net.set_unread_robot_inputs(leading_unread(a)));
    const std::vector<float> masked = net.forward(batch.images.data(), batch.joints.data(), count);
    EXPECT_GT(relative_error(masked, reading_all), 1e-3) << "the unread inputs did reach the action";

    // Moving an unread input leaves the action as it is; moving a read one does not.
    std::vector<float> moved_unread = batch.joints, moved_read = batch.joints;
    for (size_t s = 0; s < count; ++s) {
      moved_unread[s * a.joint_dim + 2] += 1.5f;
      moved_read[s * a.joint_dim + kUnread + 1] += 1.5f;
    }
    EXPECT_EQ(net.forward(batch.images.data(), moved_unread.data(), count), masked);
    EXPECT_GT(relative_error(net.forward(batch.images.data(), moved_read.data(), count), masked), 1e-3);

    // The exported weights read every input, with the unread columns at zero.
    const CnnFloatWeights w = net.weights();
    const size_t inputs = a.fc2_inputs(), first_robot = inputs - a.joint_dim;
    for (size_t row = 0; row < a.fc2_outputs; ++row) {
      for (uint32_t j = 0; j < kUnread; ++j) {
        EXPECT_EQ(w.fc2_weight[row * inputs + first_robot + j], 0.0f) << "FC2 row " << row << " input " << j;
      }
    }
    for (size_t row = 0; row < w.skip_weight.size() / inputs; ++row)
      for (uint32_t j = 0; j < kUnread; ++j) EXPECT_EQ(w.skip_weight[row * inputs + first_robot + j], 0.0f);

    CnnPolicyNet plain(a, 64);
    ASSERT_TRUE(plain.set_weights(w));
    plain.set_normalisation(batch.normalisation);
    EXPECT_LE(relative_error(plain.forward(batch.images.data(), batch.joints.data(), count), masked), 1e-6);

    const CnnFloatWeights deployed = deployable_weights(w);
    const RuntimeModel rt(export_cnn_section_float32(deployed), export_observation_normalisation_section(batch.normalisation));
    ASSERT_EQ(rt.status, CnnStatus::kOk) << cnn_status_name(rt.status);
    std::vector<float> runtime_actions(count * A);
    for (size_t s = 0; s < count; ++s) {
      ASSERT_EQ(rt.infer(batch.images.data() + s * a.image_bytes(), moved_unread.data() + s * a.joint_dim,
                         runtime_actions.data() + s * A),
                CnnStatus::kOk);
    }
    EXPECT_LE(relative_error(runtime_actions, masked), 1e-5) << (skip ? "with a linear skip" : "");
  }
}

TEST(UnreadRobotInputs, AMaskOfTheWrongSizeIsRefused) {
  const CnnArchitecture a = soft_argmax_architecture(16, false, 0);
  CnnPolicyNet net(a, 71);
  const CnnFloatWeights before = net.weights();
  EXPECT_FALSE(net.set_unread_robot_inputs(std::vector<bool>(a.joint_dim + 1, true)));
  EXPECT_FALSE(net.set_unread_robot_inputs({}));
  EXPECT_EQ(net.weights().fc2_weight, before.fc2_weight);  // nothing masked
}

}  // namespace
}  // namespace gpsplace::cnn::test
