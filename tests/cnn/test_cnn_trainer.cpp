// The eq. 11 training step: the loss value, its decrease, determinism, the NaN guard, the
// policy covariance, and the observation normalisation fit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cnn/policy_trainer.hpp"
#include "cnn_test_util.hpp"

namespace gpsplace::cnn::test {
namespace {

// Targets depend on both the image (mean brightness of channel 0) and the joints, so the
// network must use both inputs. Precisions are SPD and differ per sample.
PolicyTrainingSet synthetic_set(const CnnArchitecture& a, size_t count, uint64_t seed) {
  PolicyTrainingSet s;
  s.count = count;
  s.images = random_images(a, count, seed);
  s.joint_info = random_joints(a, count, seed + 1);
  const size_t dU = a.action_dim;
  s.target_action.resize(count * dU);
  s.precision.assign(count * dU * dU, 0.0f);
  std::mt19937_64 rng(seed + 2);
  std::uniform_real_distribution<float> u(0.5f, 2.0f);
  for (size_t n = 0; n < count; ++n) {
    double brightness = 0.0;
    for (size_t p = 0; p < a.image_height * a.image_width; ++p) {
      brightness += s.images[n * a.image_bytes() + p * a.image_channels];
    }
    brightness /= 255.0 * a.image_height * a.image_width;
    for (size_t i = 0; i < dU; ++i) {
      s.target_action[n * dU + i] = static_cast<float>(
          0.3 * s.joint_info[n * a.joint_dim + i] - 0.2 * s.joint_info[n * a.joint_dim + 6 + i] +
          0.5 * brightness);
    }
    for (size_t i = 0; i < dU; ++i) {
      s.precision[(n * dU + i) * dU + i] = u(rng);
      if (i + 1 < dU) {  // tridiagonal, diagonally dominant
        s.precision[(n * dU + i) * dU + i + 1] = 0.2f;
        s.precision[(n * dU + i + 1) * dU + i] = 0.2f;
      }
    }
  }
  return s;
}

CnnArchitecture trainer_arch() { return small_architecture(16, true, 15); }

// cnn.late_step_weight: precision i times (1 + (W - 1) t_i / (T - 1)) / (1 + (W - 1) / 2).
TEST(PolicyTrainer, RampPrecisionsOverTimeWeighsTheLastStepWTimesTheFirstAtMeanOne) {
  constexpr int T = 5;
  constexpr size_t dU = 2, n = 2 * T;
  PolicyTrainingSet set;
  set.count = n;
  std::vector<int> time_step;
  for (size_t i = 0; i < n; ++i) {
    time_step.push_back(static_cast<int>(i % T));
    const float q[4] = {2.0f + i, 0.5f, 0.5f, 1.0f + 0.25f * i};
    set.precision.insert(set.precision.end(), q, q + 4);
  }
  const std::vector<float> before = set.precision;
  // Refused, the set unchanged: a time step per sample, steps inside [0, T), W >= 1.
  EXPECT_FALSE(ramp_precisions_over_time(&set, std::vector<int>(n - 1, 0), T, 3.0, dU));
  std::vector<int> outside = time_step;
  outside[3] = T;
  EXPECT_FALSE(ramp_precisions_over_time(&set, outside, T, 3.0, dU));
  EXPECT_FALSE(ramp_precisions_over_time(&set, time_step, T, 0.5, dU));
  EXPECT_EQ(set.precision, before);
  ASSERT_TRUE(ramp_precisions_over_time(&set, time_step, T, 3.0, dU));
  double mean_weight = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double w = (1.0 + 0.5 * time_step[i]) / 2.0;  // slope (3 - 1) / 4, mean 1 + (3 - 1) / 2
    for (size_t e = 0; e < dU * dU; ++e) {
      EXPECT_FLOAT_EQ(set.precision[i * dU * dU + e], static_cast<float>(w * before[i * dU * dU + e])) << i;
    }
    mean_weight += set.precision[i * dU * dU + 1] / before[i * dU * dU + 1] / n;
  }
  EXPECT_NEAR(mean_weight, 1.0, 1e-6);
  EXPECT_FLOAT_EQ(set.precision[(T - 1) * 4 + 1] / set.precision[1], 3.0f);  // last / first
  // W = 1 leaves every precision as it was.
  const std::vector<float> ramped = set.precision;
  ASSERT_TRUE(ramp_precisions_over_time(&set, time_step, T, 1.0, dU));
  EXPECT_EQ(set.precision, ramped);
}

TEST(PolicyTrainer, LossIsEq11WithWeightDecayOnWeightsOnly) {
  const CnnArchitecture a = trainer_arch();
  CnnPolicyNet net(a, 3);
  const PolicyTrainingSet set = synthetic_set(a, 10, 100);
  PolicyTrainerConfig config;
  PolicyTrainer trainer(&net, config);
  const std::vector<float> mu = net.forward(set.images.data(), set.joint_info.data(), set.count);
  const size_t dU = a.action_dim;
  double quad = 0.0;
  for (size_t n = 0; n < set.count; ++n)
    for (size_t i = 0; i < dU; ++i)
      for (size_t j = 0; j < dU; ++j)
        quad += (set.target_action[n * dU + i] - mu[n * dU + i]) *
                set.precision[(n * dU + i) * dU + j] *
                (set.target_action[n * dU + j] - mu[n * dU + j]);
  double l2 = 0.0;
  const CnnFloatWeights w = net.weights();
  for (const std::vector<float>* t :
       {&w.conv1_weight, &w.conv2_weight, &w.fc1_weight, &w.fc2_weight, &w.fc3_weight}) {
    for (float v : *t) l2 += double(v) * v;
  }
  const double expected = 0.5 * quad / set.count + 0.005 * l2;
  EXPECT_NEAR(trainer.loss(set), expected, 1e-4 * expected);
}

TEST(PolicyTrainer, AdamStepsReduceTheLoss) {
  const CnnArchitecture a = trainer_arch();
  CnnPolicyNet net(a, 4);
  const PolicyTrainingSet set = synthetic_set(a, 40, 200);
  net.set_normalisation(fit_observation_normalisation(a, set.images.data(), set.joint_info.data(),
                                                      set.count, ImageNormalisation::kGlobal));
  PolicyTrainerConfig config;
  config.iterations = 150;
  config.batch_size = 20;
  config.learning_rate = 3e-3;
  PolicyTrainer trainer(&net, config);
  const double before = trainer.loss(set);
  const PolicyTrainReport r = trainer.train(set);
  ASSERT_EQ(r.status, PolicyTrainStatus::kOk);
  EXPECT_EQ(r.iterations, 150u);
  const double after = trainer.loss(set);
  EXPECT_LT(after, 0.5 * before) << "before " << before << " after " << after;
}

TEST(PolicyTrainer, SameSeedsGiveBitIdenticalWeights) {
  const CnnArchitecture a = trainer_arch();
  const PolicyTrainingSet set = synthetic_set(a, 12, 300);
  PolicyTrainerConfig config;
  config.iterations = 10;
  config.batch_size = 5;
  std::vector<CnnFloatWeights> results;
  for (int run = 0; run < 2; ++run) {
    CnnPolicyNet net(a, 5);
    PolicyTrainer trainer(&net, config);
    ASSERT_EQ(trainer.train(set).status, PolicyTrainStatus::kOk);
    results.push_back(net.weights());
  }
  EXPECT_EQ(results[0].conv1_weight, results[1].conv1_weight);
  EXPECT_EQ(results[0].fc1_weight, results[1].fc1_weight);
  EXPECT_EQ(results[0].fc3_bias, results[1].fc3_bias);
}

TEST(PolicyTrainer, StepSizeFollowsAHalfCosineToTheFinalRate) {
  PolicyTrainerConfig config;
  config.learning_rate = 1e-3;
  EXPECT_EQ(adam_step_size(config, 0, 100), 1e-3);  // no final rate: constant
  EXPECT_EQ(adam_step_size(config, 99, 100), 1e-3);
  config.final_learning_rate = 1e-4;
  EXPECT_DOUBLE_EQ(adam_step_size(config, 0, 101), 1e-3);
  EXPECT_DOUBLE_EQ(adam_step_size(config, 50, 101), 0.5 * (1e-3 + 1e-4));
  EXPECT_DOUBLE_EQ(adam_step_size(config, 100, 101), 1e-4);
  EXPECT_DOUBLE_EQ(adam_step_size(config, 0, 1), 1e-3);  // one step: the first rate
  for (size_t i = 1; i < 101; ++i) {
    EXPECT_LT(adam_step_size(config, i, 101), adam_step_size(config, i - 1, 101)) << "step " << i;
  }
}

// The schedule reaches Adam: with a final rate of 0 the last of two steps moves nothing, so the
// weights equal those after the first step alone (same seed, same first minibatch).
TEST(PolicyTrainer, AZeroFinalStepSizeLeavesTheLastStepWithoutEffect) {
  const CnnArchitecture a = trainer_arch();
  const PolicyTrainingSet set = synthetic_set(a, 12, 310);
  std::vector<CnnFloatWeights> results;
  for (size_t steps : {size_t{1}, size_t{2}, size_t{2}}) {
    PolicyTrainerConfig config;
    config.learning_rate = 3e-3;
    config.batch_size = 4;
    config.iterations = steps;
    if (results.size() == 1) config.final_learning_rate = 0.0;
    CnnPolicyNet net(a, 7);
    PolicyTrainer trainer(&net, config);
    ASSERT_EQ(trainer.train(set).status, PolicyTrainStatus::kOk);
    results.push_back(net.weights());
  }
  EXPECT_EQ(results[0].fc2_weight, results[1].fc2_weight);
  EXPECT_EQ(results[0].conv1_weight, results[1].conv1_weight);
  EXPECT_NE(results[0].fc2_weight, results[2].fc2_weight);  // a constant rate does move it
}

// cnn.head_train_steps: after the joint steps, steps on FC2/FC3 alone. The image path is left
// exactly as the joint steps made it (same seed, same first phase), the head moves, and the fit
// on the set improves (the synthetic targets are linear in the joints, which the head sees).
TEST(PolicyTrainer, HeadStepsTrainTheHeadAloneAndLowerTheError) {
  const CnnArchitecture a = trainer_arch();
  const PolicyTrainingSet set = synthetic_set(a, 40, 320);
  std::vector<CnnFloatWeights> results;
  std::vector<PolicyTrainReport> reports;
  for (size_t head_steps : {size_t{0}, size_t{400}}) {
    PolicyTrainerConfig config;
    config.learning_rate = 3e-3;
    config.batch_size = 8;
    config.iterations = 20;
    config.head_iterations = head_steps;
    config.head_batch_size = 16;
    CnnPolicyNet net(a, 8);
    PolicyTrainer trainer(&net, config);
    reports.push_back(trainer.train(set));
    ASSERT_EQ(reports.back().status, PolicyTrainStatus::kOk);
    results.push_back(net.weights());
  }
  EXPECT_EQ(reports[0].head_iterations, 0u);
  EXPECT_EQ(reports[1].head_iterations, 400u);
  EXPECT_EQ(reports[1].iterations, 20u);
  EXPECT_GT(reports[1].last_head_loss, 0.0);
  EXPECT_EQ(results[0].conv1_weight, results[1].conv1_weight);
  EXPECT_EQ(results[0].conv2_weight, results[1].conv2_weight);
  EXPECT_EQ(results[0].fc1_weight, results[1].fc1_weight);
  EXPECT_NE(results[0].fc2_weight, results[1].fc2_weight);
  EXPECT_NE(results[0].fc3_bias, results[1].fc3_bias);
  EXPECT_LT(reports[1].action_rms_error, 0.7 * reports[0].action_rms_error)
      << reports[0].action_rms_error << " -> " << reports[1].action_rms_error;
}

// A non-finite loss in the head phase stops it too, and the call's start is restored. (No joint
// steps, so the bad sample reaches the head phase first.)
TEST(PolicyTrainer, NonFiniteHeadLossKeepsThePreviousWeights) {
  const CnnArchitecture a = trainer_arch();
  const size_t dU = a.action_dim;
  CnnPolicyNet net(a, 9);
  PolicyTrainingSet set = synthetic_set(a, 8, 330);
  PolicyTrainerConfig config;
  config.iterations = 0;
  config.head_iterations = 5;
  config.batch_size = 8;  // every step sees the bad sample
  PolicyTrainer trainer(&net, config);
  const PolicyTrainReport good = trainer.train(set);
  ASSERT_EQ(good.status, PolicyTrainStatus::kOk);
  ASSERT_EQ(good.head_iterations, 5u);
  const CnnFloatWeights before = net.weights();
  set.precision[(3 * dU + 2) * dU + 2] = std::numeric_limits<float>::infinity();
  const PolicyTrainReport r = trainer.train(set);
  EXPECT_EQ(r.status, PolicyTrainStatus::kNonFiniteLoss);
  EXPECT_EQ(r.head_iterations, 0u);
  EXPECT_EQ(net.weights().fc2_weight, before.fc2_weight);
  EXPECT_EQ(net.weights().conv1_weight, before.conv1_weight);
}

TEST(PolicyTrainer, NonFiniteLossKeepsThePreviousWeights) {
  const CnnArchitecture a = trainer_arch();
  CnnPolicyNet net(a, 6);
  PolicyTrainingSet set = synthetic_set(a, 8, 400);
  PolicyTrainerConfig config;
  config.iterations = 3;
  config.batch_size = 8;  // every step sees the bad sample
  PolicyTrainer trainer(&net, config);
  ASSERT_EQ(trainer.train(set).status, PolicyTrainStatus::kOk);  // some Adam history first
  const CnnFloatWeights before = net.weights();
  set.target_action[5] = std::numeric_limits<float>::quiet_NaN();
  const PolicyTrainReport r = trainer.train(set);
  EXPECT_EQ(r.status, PolicyTrainStatus::kNonFiniteLoss);
  EXPECT_EQ(r.iterations, 0u);
  const CnnFloatWeights after = net.weights();
  EXPECT_EQ(before.conv1_weight, after.conv1_weight);
  EXPECT_EQ(before.fc2_weight, after.fc2_weight);
  EXPECT_EQ(before.fc3_bias, after.fc3_bias);
  // Training resumes normally on clean data.
  set.target_action[5] = 0.0f;
  EXPECT_EQ(trainer.train(set).status, PolicyTrainStatus::kOk);

  PolicyTrainingSet bad = set;
  bad.precision.pop_back();
  EXPECT_EQ(trainer.train(bad).status, PolicyTrainStatus::kSizeMismatch);
  EXPECT_EQ(trainer.train(PolicyTrainingSet{}).status, PolicyTrainStatus::kEmptySet);
}

// Black 16x16 images with a bright 3x3 square; the label is its centre, normalised to [-1, 1].
PoseTrainingSet bright_square_set(const CnnArchitecture& a, size_t count, uint64_t seed) {
  PoseTrainingSet p;
  p.count = count;
  p.outputs = 2;
  p.images.assign(count * a.image_bytes(), 0);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> where(1, static_cast<int>(a.image_width) - 2);
  const double half = 0.5 * (a.image_width - 3);
  for (size_t n = 0; n < count; ++n) {
    const int cx = where(rng), cy = where(rng);
    for (int y = cy - 1; y <= cy + 1; ++y)
      for (int x = cx - 1; x <= cx + 1; ++x)
        for (size_t c = 0; c < a.image_channels; ++c)
          p.images[n * a.image_bytes() + (static_cast<size_t>(y) * a.image_width + x) * a.image_channels + c] = 255;
    p.position.push_back(static_cast<float>((cx - 1 - half) / half));
    p.position.push_back(static_cast<float>((cy - 1 - half) / half));
  }
  return p;
}

TEST(PolicyTrainerPose, TheHeadLearnsWhereTheSquareIsOnImagesItNeverSaw) {
  const CnnArchitecture a = soft_argmax_architecture(16, false, 0);
  CnnPolicyNet net(a, 8);
  const PolicyTrainingSet set = synthetic_set(a, 20, 500);
  const PoseTrainingSet train = bright_square_set(a, 200, 501), held_out = bright_square_set(a, 50, 502);
  PolicyTrainerConfig config;
  config.iterations = 400;
  config.batch_size = 20;
  config.learning_rate = 3e-3;
  config.pose_outputs = 2;
  config.pose_weight = 10.0;
  PolicyTrainer trainer(&net, config);
  const double before = trainer.pose_rms(held_out);
  const PolicyTrainReport r = trainer.train(set, &train);
  ASSERT_EQ(r.status, PolicyTrainStatus::kOk);
  const double after = trainer.pose_rms(held_out);
  EXPECT_NEAR(r.pose_rms_error, trainer.pose_rms(train), 1e-6);
  // The labels' own RMS is about 0.6: the head must do far better than predicting the centre.
  EXPECT_LT(after, 0.15) << "before " << before;
  EXPECT_LT(after, 0.3 * before);
  // The exported policy is the network alone.
  EXPECT_TRUE(net.set_weights(net.weights()));
}

TEST(PolicyTrainerPose, OffOrWithoutASetItTrainsExactlyAsBeforeAndBadSetsAreRefused) {
  const CnnArchitecture a = soft_argmax_architecture(16, false, 0);
  const PolicyTrainingSet set = synthetic_set(a, 12, 600);
  const PoseTrainingSet pose = bright_square_set(a, 10, 601);
  PolicyTrainerConfig plain;
  plain.iterations = 10;
  plain.batch_size = 5;
  PolicyTrainerConfig weightless = plain;
  weightless.pose_outputs = 2;  // a head, but no weight on its term
  std::vector<CnnFloatWeights> results;
  for (const PolicyTrainerConfig& config : {plain, weightless}) {
    CnnPolicyNet net(a, 9);
    PolicyTrainer trainer(&net, config);
    ASSERT_EQ(trainer.train(set, &pose).status, PolicyTrainStatus::kOk);
    results.push_back(net.weights());
  }
  EXPECT_EQ(results[0].conv1_weight, results[1].conv1_weight);
  EXPECT_EQ(results[0].fc3_bias, results[1].fc3_bias);

  PolicyTrainerConfig on = plain;
  on.pose_outputs = 2;
  on.pose_weight = 1.0;
  CnnPolicyNet net(a, 9);
  PolicyTrainer trainer(&net, on);
  PoseTrainingSet wrong = pose;
  wrong.outputs = 3;
  EXPECT_EQ(trainer.train(set, &wrong).status, PolicyTrainStatus::kSizeMismatch);
  EXPECT_TRUE(std::isnan(trainer.pose_rms(wrong)));
  wrong = pose;
  wrong.images.pop_back();
  EXPECT_EQ(trainer.train(set, &wrong).status, PolicyTrainStatus::kSizeMismatch);
  EXPECT_EQ(net.weights().conv1_weight, CnnPolicyNet(a, 9).weights().conv1_weight);  // nothing trained
  ASSERT_EQ(trainer.train(set, &pose).status, PolicyTrainStatus::kOk);
  EXPECT_NE(net.weights().conv1_weight, results[0].conv1_weight);  // the pose term moved the image path
  CnnPolicyNet headless(a, 9);
  EXPECT_TRUE(std::isnan(PolicyTrainer(&headless, plain).pose_rms(pose)));
}

TEST(PolicyCovariance, IsTheInverseOfTheMeanPrecision) {
  const size_t dU = 3;
  const std::vector<float> precision = {2, 0, 0, 0, 4, 1, 0, 1, 3,   // sample 0
                                        4, 0, 0, 0, 2, 1, 0, 1, 5};  // sample 1
  Eigen::MatrixXd cov;
  ASSERT_TRUE(policy_covariance_from_precisions(precision.data(), 2, dU, &cov));
  Eigen::MatrixXd mean(3, 3);
  mean << 3, 0, 0, 0, 3, 1, 0, 1, 4;
  EXPECT_TRUE((cov * mean).isApprox(Eigen::MatrixXd::Identity(3, 3), 1e-12));
  const std::vector<float> singular = {1, 1, 1, 1};
  EXPECT_FALSE(policy_covariance_from_precisions(singular.data(), 1, 2, &cov));
  EXPECT_FALSE(policy_covariance_from_precisions(precision.data(), 0, dU, &cov));
}

TEST(ObservationNormalisationFit, MeanAndStdPerChannelAndGlobal) {
  CnnArchitecture a = small_architecture(2, false, 26);
  a.joint_dim = 2;
  // Two 2x2 images: channel 0 all 0 or all 255; channel 1 constant 51; channel 2 = 102.
  std::vector<uint8_t> images(2 * 4 * 3);
  for (size_t s = 0; s < 2; ++s)
    for (size_t p = 0; p < 4; ++p) {
      images[(s * 4 + p) * 3 + 0] = s == 0 ? 0 : 255;
      images[(s * 4 + p) * 3 + 1] = 51;
      images[(s * 4 + p) * 3 + 2] = 102;
    }
  const std::vector<float> joints = {1.0f, 5.0f, 3.0f, 5.0f};
  const ObservationNormalisation n =
      fit_observation_normalisation(a, images.data(), joints.data(), 2, ImageNormalisation::kPerChannel);
  EXPECT_FLOAT_EQ(n.joint_mean[0], 2.0f);
  EXPECT_FLOAT_EQ(n.joint_std[0], 1.0f);
  EXPECT_FLOAT_EQ(n.joint_mean[1], 5.0f);
  EXPECT_FLOAT_EQ(n.joint_std[1], 1e-3f);  // constant joint: floored
  EXPECT_FLOAT_EQ(n.image_mean[0], 0.5f);
  EXPECT_FLOAT_EQ(n.image_std[0], 0.5f);
  EXPECT_FLOAT_EQ(n.image_mean[1], 0.2f);
  EXPECT_FLOAT_EQ(n.image_std[1], 1e-3f);
  const ObservationNormalisation g =
      fit_observation_normalisation(a, images.data(), joints.data(), 2, ImageNormalisation::kGlobal);
  const double mean = (0.5 + 0.2 + 0.4) / 3.0;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(g.image_mean[c], mean, 1e-6);
  EXPECT_EQ(g.image_std[0], g.image_std[2]);
}

// Re-centring the joint inputs moves FC2's joint columns and bias so that the function stays:
// the same observations give the same actions, for a net with FC1 and one without.
TEST(JointNormalisationRescale, KeepsTheNetworksFunction) {
  for (const uint32_t fc1 : {15u, 0u}) {
    const CnnArchitecture a = small_architecture(16, true, fc1);
    CnnPolicyNet net(a, 7);
    ObservationNormalisation start = identity_normalisation(a);
    for (size_t k = 0; k < a.joint_dim; ++k) {
      start.joint_mean[k] = 0.1f * static_cast<float>(k);
      start.joint_std[k] = 0.5f + 0.05f * static_cast<float>(k);
    }
    net.set_normalisation(start);
    const size_t count = 6;
    const std::vector<uint8_t> images = random_images(a, count, 3);
    const std::vector<float> joints = random_joints(a, count, 4);
    const std::vector<float> before = net.forward(images.data(), joints.data(), count);
    std::vector<float> mean(a.joint_dim), std_dev(a.joint_dim);
    for (size_t k = 0; k < a.joint_dim; ++k) {
      mean[k] = -0.3f + 0.07f * static_cast<float>(k);
      std_dev[k] = 2.0f / (1.0f + static_cast<float>(k));  // 2 ... 0.15: both wider and narrower
    }
    ASSERT_TRUE(net.rescale_joint_normalisation(mean, std_dev));
    EXPECT_EQ(net.normalisation().joint_mean, mean);
    EXPECT_EQ(net.normalisation().joint_std, std_dev);
    const std::vector<float> after = net.forward(images.data(), joints.data(), count);
    ASSERT_EQ(after.size(), before.size());
    for (size_t i = 0; i < before.size(); ++i) EXPECT_NEAR(after[i], before[i], 1e-5 * (1.0 + std::fabs(before[i])));
    // A zero std or a wrong size is refused and changes nothing.
    std::vector<float> bad = std_dev;
    bad[2] = 0.0f;
    EXPECT_FALSE(net.rescale_joint_normalisation(mean, bad));
    EXPECT_FALSE(net.rescale_joint_normalisation(std::vector<float>(a.joint_dim + 1, 0.0f), std_dev));
    EXPECT_EQ(net.normalisation().joint_std, std_dev);
  }
}

}  // namespace
}  // namespace gpsplace::cnn::test
