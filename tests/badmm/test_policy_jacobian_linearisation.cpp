// π̂ from the network's own derivative (policy_jacobian_linearisation.hpp): first-order
// agreement with the network, zero columns for state it does not read, the covariance the
// spread of the samples' offsets adds, and a status for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "../cnn/cnn_test_util.hpp"
#include "cnn/policy_net.hpp"
#include "train/policy_jacobian_linearisation.hpp"

namespace gpsplace::host {
namespace {

constexpr int kJacSteps = 3;        // T
constexpr int kJacStateInputs = 10; // the network reads x[0:10] of its 12 joint inputs
constexpr int kJacStateDim = 14;    // dX: four more state values it does not read

// N samples of T steps: random images, states, and joint_info[0:kJacStateInputs] = x[0:kJacStateInputs].
ConditionObservations random_jacobian_observations(const cnn::CnnArchitecture& a, int samples, uint64_t seed) {
  ConditionObservations o;
  o.steps = kJacSteps;
  const size_t count = static_cast<size_t>(samples) * kJacSteps;
  o.images = cnn::test::random_images(a, count, seed);
  o.joint_info = cnn::test::random_joints(a, count, seed + 1);
  std::mt19937_64 rng(seed + 2);
  std::normal_distribution<double> normal(0.0, 0.5);
  for (int s = 0; s < samples; ++s) {
    Eigen::MatrixXd x(kJacSteps + 1, kJacStateDim);
    for (int t = 0; t <= kJacSteps; ++t)
      for (int i = 0; i < kJacStateDim; ++i) x(t, i) = normal(rng);
    for (int t = 0; t < kJacSteps; ++t)
      for (int i = 0; i < kJacStateInputs; ++i) {
        const size_t c = static_cast<size_t>(s * kJacSteps + t);
        o.joint_info[c * a.joint_dim + i] = static_cast<float>(x(t, i));
        x(t, i) = o.joint_info[c * a.joint_dim + i];  // the float the network reads
      }
    o.X.push_back(x);
  }
  return o;
}

cnn::CnnArchitecture jacobian_test_architecture() { return cnn::test::small_architecture(16, true, 15); }

TEST(PolicyJacobianLinearisation, AgreesWithTheNetworkToFirstOrder) {
  const cnn::CnnArchitecture a = jacobian_test_architecture();
  const cnn::CnnPolicyNet net(a, 7);
  const ConditionObservations o = random_jacobian_observations(a, 1, 11);
  const Eigen::MatrixXd sigma_pi = 0.01 * Eigen::MatrixXd::Identity(a.action_dim, a.action_dim);
  gps::LinearGaussianPolicy lin;
  ASSERT_EQ(fit_policy_jacobian_linearisation(net, o, kJacStateInputs, sigma_pi, kJacSteps + 1, &lin), gps::Status::kOk);
  ASSERT_EQ(gps::horizon(lin), kJacSteps + 1);
  const std::vector<float> base = net.forward(o.images.data(), o.joint_info.data(), kJacSteps);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int t = 0; t < kJacSteps; ++t) {
    // The columns of the state the network does not read are zero.
    EXPECT_EQ(lin.K[t].rightCols(kJacStateDim - kJacStateInputs).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT(lin.K[t].leftCols(kJacStateInputs).cwiseAbs().maxCoeff(), 1e-3);
    // One sample: the mean passes through the network's action, the covariance is Σπ.
    Eigen::VectorXd mu(a.action_dim);
    for (uint32_t u = 0; u < a.action_dim; ++u) mu(u) = base[t * a.action_dim + u];
    EXPECT_LT((lin.K[t] * o.X[0].row(t).transpose() + lin.k[t] - mu).norm(), 1e-5);
    EXPECT_LT((lin.pol_covar[t] - sigma_pi).norm(), 1e-9);
    // A small move of the inputs the network reads: π̂'s prediction of the change is the network's.
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(kJacStateDim);
    for (int i = 0; i < kJacStateInputs; ++i) delta(i) = 1e-3 * normal(rng);
    for (int i = kJacStateInputs; i < kJacStateDim; ++i) delta(i) = 1.0;  // not read: must not matter
    std::vector<float> moved(o.joint_info.begin() + t * a.joint_dim, o.joint_info.begin() + (t + 1) * a.joint_dim);
    for (int i = 0; i < kJacStateInputs; ++i) moved[i] += static_cast<float>(delta(i));
    const std::vector<float> y = net.forward(o.images.data() + t * a.image_bytes(), moved.data(), 1);
    Eigen::VectorXd change(a.action_dim);
    for (uint32_t u = 0; u < a.action_dim; ++u) change(u) = y[u] - mu(u);
    const Eigen::VectorXd predicted = lin.K[t] * delta;
    EXPECT_GT(change.norm(), 1e-6) << "step " << t;
    EXPECT_LT((predicted - change).norm(), 0.05 * change.norm() + 2e-6) << "step " << t;
  }
  // Beyond T: copies of the last step.
  EXPECT_EQ(lin.K[kJacSteps], lin.K[kJacSteps - 1]);
  EXPECT_EQ(lin.k[kJacSteps], lin.k[kJacSteps - 1]);
}

TEST(PolicyJacobianLinearisation, TheSamplesSpreadAddsToTheCovariance) {
  const cnn::CnnArchitecture a = jacobian_test_architecture();
  const cnn::CnnPolicyNet net(a, 3);
  const int N = 4;
  const ConditionObservations o = random_jacobian_observations(a, N, 21);
  const Eigen::MatrixXd sigma_pi = 0.02 * Eigen::MatrixXd::Identity(a.action_dim, a.action_dim);
  gps::LinearGaussianPolicy lin;
  ASSERT_EQ(fit_policy_jacobian_linearisation(net, o, kJacStateInputs, sigma_pi, kJacSteps, &lin), gps::Status::kOk);
  const std::vector<float> mean = net.forward(o.images.data(), o.joint_info.data(), N * kJacSteps);
  for (int t = 0; t < kJacSteps; ++t) {
    // k̂ is the mean offset, Ŝ − Σπ the offsets' scatter about it (PSD, here not zero: the
    // samples' images differ).
    std::vector<Eigen::VectorXd> offsets;
    Eigen::VectorXd k = Eigen::VectorXd::Zero(a.action_dim);
    for (int s = 0; s < N; ++s) {
      Eigen::VectorXd mu(a.action_dim);
      for (uint32_t u = 0; u < a.action_dim; ++u) mu(u) = mean[(s * kJacSteps + t) * a.action_dim + u];
      offsets.push_back(mu - lin.K[t] * o.X[s].row(t).transpose());
      k += offsets.back() / N;
    }
    EXPECT_LT((lin.k[t] - k).norm(), 1e-6);
    Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(a.action_dim, a.action_dim);
    for (const Eigen::VectorXd& r : offsets) scatter += (r - k) * (r - k).transpose() / N;
    EXPECT_LT((lin.pol_covar[t] - sigma_pi - scatter).norm(), 1e-6 * (1.0 + scatter.norm()));
    EXPECT_GT(scatter.trace(), 0.0);
  }
}

TEST(PolicyJacobianLinearisation, BadInputIsAStatus) {
  const cnn::CnnArchitecture a = jacobian_test_architecture();
  const cnn::CnnPolicyNet net(a, 3);
  const ConditionObservations o = random_jacobian_observations(a, 2, 31);
  const Eigen::MatrixXd sigma_pi = Eigen::MatrixXd::Identity(a.action_dim, a.action_dim);
  gps::LinearGaussianPolicy lin;
  EXPECT_EQ(fit_policy_jacobian_linearisation(net, o, static_cast<int>(a.joint_dim) + 1, sigma_pi, kJacSteps, &lin),
            gps::Status::kInvalidInput);  // more state inputs than the network reads
  EXPECT_EQ(fit_policy_jacobian_linearisation(net, o, kJacStateInputs, sigma_pi, kJacSteps - 1, &lin),
            gps::Status::kInvalidInput);  // fewer steps than the samples have
  ConditionObservations short_images = o;
  short_images.images.pop_back();
  EXPECT_EQ(fit_policy_jacobian_linearisation(net, short_images, kJacStateInputs, sigma_pi, kJacSteps, &lin),
            gps::Status::kInvalidInput);
  EXPECT_EQ(fit_policy_jacobian_linearisation(net, o, kJacStateInputs, Eigen::MatrixXd::Identity(2, 2), kJacSteps, &lin),
            gps::Status::kInvalidInput);
  EXPECT_EQ(fit_policy_jacobian_linearisation(net, o, kJacStateInputs, -sigma_pi, kJacSteps, &lin),
            gps::Status::kNotPositiveDefinite);
}

}  // namespace
}  // namespace gpsplace::host
