#include "gps/dynamics_fit.hpp"

#include <random>

#include <gtest/gtest.h>

#include "gps/dynamics_prior_gmm.hpp"
#include "linear_system_fixture.hpp"

namespace gpsplace::gps {
namespace {

// Rollouts with a wide exploration policy so that [x; u] is well excited.
SampleBatch excited_rollouts(const LinearGaussianDynamics& truth, int N, std::mt19937_64& rng) {
  const int T = horizon(truth);
  const int dX = state_dim(truth);
  const int dU = action_dim(truth);
  LinearGaussianPolicy explore = testing::random_policy(T, dX, dU, rng, 0.1, 1.0);
  LinearGaussianDynamics start = truth;
  start.x0sigma = Eigen::MatrixXd::Identity(dX, dX);
  return testing::rollouts(start, explore, N, rng);
}

TEST(DynamicsFit, RecoversKnownLinearGaussianSystem) {
  std::mt19937_64 rng(11);
  const int T = 4, dX = 3, dU = 2, N = 20000;
  const LinearGaussianDynamics truth = testing::random_dynamics(T, dX, dU, rng, 0.1);
  const SampleBatch batch = excited_rollouts(truth, N, rng);
  LinearGaussianDynamics fit;
  ASSERT_EQ(fit_dynamics(batch, nullptr, DynamicsFitConfig{}, &fit), Status::kOk);
  ASSERT_EQ(horizon(fit), T);
  for (int t = 0; t + 1 < T; ++t) {
    // Standard error of a regression coefficient ≈ σ_w / (σ_xu √N) ≈ 0.1 / (1·141) ≈ 7e-4;
    // tolerances are ~7 standard errors.
    EXPECT_LT((fit.Fm[t] - truth.Fm[t]).cwiseAbs().maxCoeff(), 5e-3) << "t=" << t;
    EXPECT_LT((fit.fv[t] - truth.fv[t]).cwiseAbs().maxCoeff(), 1e-2) << "t=" << t;
    // Relative standard error of a covariance entry ≈ √(2/N) = 1 %.
    EXPECT_LT((fit.dyn_covar[t] - truth.dyn_covar[t]).norm() / truth.dyn_covar[t].norm(), 0.05) << "t=" << t;
  }
  // The last step is an explicit copy of the one before.
  EXPECT_EQ(fit.Fm[T - 1], fit.Fm[T - 2]);
  EXPECT_EQ(fit.fv[T - 1], fit.fv[T - 2]);
  EXPECT_EQ(fit.dyn_covar[T - 1], fit.dyn_covar[T - 2]);
  // x0 ~ N(x0mu, I): the mean within 5 standard errors (1/√N ≈ 0.007).
  EXPECT_LT((fit.x0mu - truth.x0mu).cwiseAbs().maxCoeff(), 0.035);
  EXPECT_LT((fit.x0sigma - Eigen::MatrixXd::Identity(dX, dX)).cwiseAbs().maxCoeff(), 0.05);
}

TEST(DynamicsFit, InitialStateCovarianceHasDiagonalFloor) {
  SampleBatch batch;
  for (int n = 0; n < 3; ++n) {
    batch.X.push_back(Eigen::MatrixXd::Ones(3, 2));
    batch.U.push_back(Eigen::MatrixXd::Constant(3, 1, 0.5 * n));
  }
  DynamicsFitConfig config;
  config.initial_state_var = 1e-4;
  LinearGaussianDynamics fit;
  ASSERT_EQ(fit_dynamics(batch, nullptr, config, &fit), Status::kOk);
  EXPECT_LT((fit.x0sigma - 1e-4 * Eigen::MatrixXd::Identity(2, 2)).norm(), 1e-15);
  EXPECT_LT((fit.x0mu - Eigen::VectorXd::Ones(2)).norm(), 1e-15);
}

TEST(DynamicsFit, PriorPullsFewSampleFitTowardsMixture) {
  std::mt19937_64 rng(12);
  const int T = 6, dX = 3, dU = 2;
  const LinearGaussianDynamics truth = testing::random_dynamics(T, dX, dU, rng, 0.05);
  // The prior sees many trajectories of the true system; the fit sees only two.
  DynamicsPriorGmmConfig prior_config;
  prior_config.max_samples = 200;
  prior_config.max_clusters = 4;
  DynamicsPriorGmm prior = make_dynamics_prior(prior_config, dX, dU);
  ASSERT_EQ(update_dynamics_prior(excited_rollouts(truth, 200, rng), 5, &prior), Status::kOk);
  EXPECT_EQ(cluster_count(prior.gmm), 4);
  const SampleBatch few = excited_rollouts(truth, 2, rng);

  LinearGaussianDynamics with_prior, without_prior;
  ASSERT_EQ(fit_dynamics(few, &prior, DynamicsFitConfig{}, &with_prior), Status::kOk);
  ASSERT_EQ(fit_dynamics(few, nullptr, DynamicsFitConfig{}, &without_prior), Status::kOk);
  for (int t = 0; t + 1 < T; ++t) {
    // The prior's own conditional at this step's data.
    Eigen::MatrixXd tuples(2, 2 * dX + dU);
    for (int n = 0; n < 2; ++n) tuples.row(n) << few.X[n].row(t), few.U[n].row(t), few.X[n].row(t + 1);
    NiwPrior niw;
    ASSERT_EQ(evaluate_dynamics_prior(prior, tuples, &niw), Status::kOk);
    Eigen::MatrixXd F_prior, S_prior;
    Eigen::VectorXd f_prior;
    ASSERT_EQ(condition_joint_gaussian(niw.mu0, niw.Phi / niw.n0, dX, dU, 1e-6, &F_prior, &f_prior, &S_prior),
              Status::kOk);
    const double d_with = (with_prior.Fm[t] - F_prior).norm();
    const double d_without = (without_prior.Fm[t] - F_prior).norm();
    EXPECT_LT(d_with, d_without) << "t=" << t;
    // And, the prior being right, closer to the truth as well.
    EXPECT_LT((with_prior.Fm[t] - truth.Fm[t]).norm(), (without_prior.Fm[t] - truth.Fm[t]).norm()) << "t=" << t;
  }
}

TEST(DynamicsPrior, BufferIsBoundedAndClusterCountFollowsConfig) {
  std::mt19937_64 rng(13);
  const int T = 5, dX = 2, dU = 1;
  const LinearGaussianDynamics truth = testing::random_dynamics(T, dX, dU, rng, 0.05);
  DynamicsPriorGmmConfig config;  // public defaults: 20 samples, 40 per cluster, 20 clusters
  DynamicsPriorGmm prior = make_dynamics_prior(config, dX, dU);
  for (int round = 0; round < 6; ++round) {
    ASSERT_EQ(update_dynamics_prior(excited_rollouts(truth, 5, rng), 1, &prior), Status::kOk);
  }
  EXPECT_EQ(prior.buffered_tuples.size(), 20u);
  // 20 trajectories × 4 tuples = 80 tuples → ⌊80/40⌋ = 2 clusters.
  EXPECT_EQ(cluster_count(prior.gmm), 2);
  EXPECT_EQ(prior_cluster_count(config, 10), 2);
  EXPECT_EQ(prior_cluster_count(config, 400), 10);
  EXPECT_EQ(prior_cluster_count(config, 100000), 20);
  // Dims that disagree with the prior are rejected.
  EXPECT_EQ(update_dynamics_prior(excited_rollouts(testing::random_dynamics(T, 3, 1, rng), 2, rng), 1, &prior),
            Status::kInvalidInput);
}

TEST(DynamicsFit, RejectsInvalidBatches) {
  LinearGaussianDynamics fit;
  SampleBatch empty;
  EXPECT_EQ(fit_dynamics(empty, nullptr, DynamicsFitConfig{}, &fit), Status::kInvalidInput);
  SampleBatch one_step;
  one_step.X.push_back(Eigen::MatrixXd::Zero(1, 2));
  one_step.U.push_back(Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(fit_dynamics(one_step, nullptr, DynamicsFitConfig{}, &fit), Status::kInvalidInput);
  SampleBatch ragged;
  ragged.X = {Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXd::Zero(4, 2)};
  ragged.U = {Eigen::MatrixXd::Zero(3, 1), Eigen::MatrixXd::Zero(4, 1)};
  EXPECT_EQ(fit_dynamics(ragged, nullptr, DynamicsFitConfig{}, &fit), Status::kInvalidInput);
}

}  // namespace
}  // namespace gpsplace::gps
