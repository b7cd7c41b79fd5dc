#include "gps/gmm.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "linear_system_fixture.hpp"

namespace gpsplace::gps {
namespace {

// Points from three well-separated Gaussian blobs in D = 4 with different covariances.
Eigen::MatrixXd three_blobs(int per_blob, std::mt19937_64& rng, std::vector<Eigen::VectorXd>* centres) {
  const int D = 4;
  centres->clear();
  centres->push_back((Eigen::VectorXd(D) << 5, 0, 0, 0).finished());
  centres->push_back((Eigen::VectorXd(D) << -5, 3, 0, 1).finished());
  centres->push_back((Eigen::VectorXd(D) << 0, -4, 6, -2).finished());
  Eigen::MatrixXd points(3 * per_blob, D);
  for (int b = 0; b < 3; ++b) {
    const Eigen::MatrixXd L = testing::random_spd(D, rng, 0.5, 0.05).llt().matrixL();
    for (int i = 0; i < per_blob; ++i) {
      points.row(b * per_blob + i) = testing::draw_gaussian((*centres)[b], L, rng).transpose();
    }
  }
  return points;
}

TEST(Gmm, SameSeedGivesIdenticalFit) {
  std::mt19937_64 rng(1);
  std::vector<Eigen::VectorXd> centres;
  const Eigen::MatrixXd points = three_blobs(100, rng, &centres);
  Gmm a, b, c;
  GmmFitReport ra, rb;
  ASSERT_EQ(fit_gmm(points, 5, GmmFitConfig{}, 42, &a, &ra), Status::kOk);
  ASSERT_EQ(fit_gmm(points, 5, GmmFitConfig{}, 42, &b, &rb), Status::kOk);
  ASSERT_EQ(fit_gmm(points, 5, GmmFitConfig{}, 43, &c, nullptr), Status::kOk);
  ASSERT_EQ(cluster_count(a), 5);
  EXPECT_EQ(ra.objective_history, rb.objective_history);
  EXPECT_EQ(a.log_weights, b.log_weights);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(a.means[k], b.means[k]);
    EXPECT_EQ(a.covariances[k], b.covariances[k]);
  }
  // A different seed starts elsewhere (5 clusters over 3 blobs have many local optima).
  bool any_difference = false;
  for (int k = 0; k < 5; ++k) any_difference |= (a.means[k] - c.means[k]).norm() > 1e-6;
  EXPECT_TRUE(any_difference);
}

TEST(Gmm, ObjectiveAndLogLikelihoodNeverDecrease) {
  std::mt19937_64 rng(2);
  std::vector<Eigen::VectorXd> centres;
  const Eigen::MatrixXd points = three_blobs(150, rng, &centres);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Gmm gmm;
    GmmFitReport report;
    GmmFitConfig config;
    config.relative_tolerance = 1e-12;  // run many iterations
    config.max_iterations = 60;
    ASSERT_EQ(fit_gmm(points, 6, config, seed, &gmm, &report), Status::kOk);
    ASSERT_GE(report.objective_history.size(), 3u);
    for (std::size_t i = 1; i < report.objective_history.size(); ++i) {
      const double prev = report.objective_history[i - 1];
      // EM on the penalised objective is monotone; slack only for rounding.
      EXPECT_GE(report.objective_history[i], prev - 1e-9 * std::abs(prev)) << "iteration " << i;
      // The penalty is tiny (covariance_regularization = 1e-6), so the data log-likelihood is
      // non-decreasing too up to the change of the penalty term.
      const double prev_ll = report.log_likelihood_history[i - 1];
      EXPECT_GE(report.log_likelihood_history[i], prev_ll - 1e-6 * std::abs(prev_ll)) << "iteration " << i;
    }
  }
}

TEST(Gmm, RecoversSeparatedClusters) {
  std::mt19937_64 rng(3);
  std::vector<Eigen::VectorXd> centres;
  const Eigen::MatrixXd points = three_blobs(300, rng, &centres);
  Gmm gmm;
  GmmFitReport report;
  ASSERT_EQ(fit_gmm(points, 3, GmmFitConfig{}, 7, &gmm, &report), Status::kOk);
  EXPECT_TRUE(report.converged);
  for (const Eigen::VectorXd& c : centres) {
    double best = 1e9;
    for (const Eigen::VectorXd& m : gmm.means) best = std::min(best, (m - c).norm());
    EXPECT_LT(best, 0.15);  // blob std ≈ 0.5, 300 points: standard error ≈ 0.03 per axis
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::exp(gmm.log_weights(k)), 1.0 / 3.0, 1e-3);

  Eigen::MatrixXd resp;
  ASSERT_EQ(gmm_responsibilities(gmm, points, &resp), Status::kOk);
  for (Eigen::Index i = 0; i < resp.rows(); ++i) ASSERT_NEAR(resp.row(i).sum(), 1.0, 1e-12);
}

TEST(Gmm, MixtureMomentsOfTwoClusters) {
  Gmm gmm;
  gmm.log_weights = Eigen::Vector2d(std::log(0.25), std::log(0.75));
  gmm.means = {Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 0)};
  gmm.covariances = {Eigen::Matrix2d::Identity(), 2 * Eigen::Matrix2d::Identity()};
  Eigen::VectorXd mu;
  Eigen::MatrixXd sigma;
  ASSERT_EQ(gmm_mixture_moments(gmm, Eigen::Vector2d(0.25, 0.75), &mu, &sigma), Status::kOk);
  EXPECT_NEAR(mu(0), 3.0, 1e-14);
  EXPECT_NEAR(mu(1), 0.0, 1e-14);
  // Var along x: 0.25·(1 + 9) + 0.75·(2 + 1) = 4.75; along y: 0.25 + 1.5 = 1.75.
  EXPECT_NEAR(sigma(0, 0), 4.75, 1e-14);
  EXPECT_NEAR(sigma(1, 1), 1.75, 1e-14);
  EXPECT_NEAR(sigma(0, 1), 0.0, 1e-14);
}

TEST(Gmm, RegularisationIsOnTheDiagonalOnly) {
  // Identical points: the scatter is zero, so each covariance is exactly the diagonal floor.
  const Eigen::MatrixXd points = Eigen::MatrixXd::Constant(20, 3, 1.5);
  Gmm gmm;
  GmmFitConfig config;
  config.covariance_regularization = 1e-4;
  ASSERT_EQ(fit_gmm(points, 1, config, 0, &gmm, nullptr), Status::kOk);
  const Eigen::MatrixXd expected = 1e-4 * Eigen::MatrixXd::Identity(3, 3);
  EXPECT_LT((gmm.covariances[0] - expected).norm(), 1e-15);
}

TEST(Gmm, BadInputReturnsStatus) {
  Gmm gmm;
  EXPECT_EQ(fit_gmm(Eigen::MatrixXd(0, 3), 2, GmmFitConfig{}, 0, &gmm, nullptr), Status::kInvalidInput);
  Eigen::MatrixXd nan_points = Eigen::MatrixXd::Zero(5, 2);
  nan_points(2, 1) = std::nan("");
  EXPECT_EQ(fit_gmm(nan_points, 2, GmmFitConfig{}, 0, &gmm, nullptr), Status::kInvalidInput);
  EXPECT_EQ(fit_gmm(Eigen::MatrixXd::Ones(5, 2), 0, GmmFitConfig{}, 0, &gmm, nullptr), Status::kInvalidInput);
  GmmFitConfig no_reg;
  no_reg.covariance_regularization = 0.0;
  EXPECT_EQ(fit_gmm(Eigen::MatrixXd::Ones(5, 2), 1, no_reg, 0, &gmm, nullptr), Status::kInvalidInput);
}

}  // namespace
}  // namespace gpsplace::gps
