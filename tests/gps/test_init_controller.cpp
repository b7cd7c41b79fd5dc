#include "gps/init_controller.hpp"

#include <random>

#include <gtest/gtest.h>

#include "linear_system_fixture.hpp"

namespace gpsplace::gps {
namespace {

InitControllerConfig ur10_config(std::mt19937_64& rng) {
  InitControllerConfig c;
  c.x0 = Eigen::VectorXd::Zero(30);
  c.x0.head(6) = testing::random_matrix(6, 1, rng, 1.0);       // start pose, rad
  c.x0.segment(12, 9) = testing::random_matrix(9, 1, rng, 0.5);  // object points, m
  c.init_var = 0.01;
  return c;
}

void expect_requested_covariance_and_zero_mean(const InitControllerConfig& c, const LinearGaussianPolicy& p) {
  ASSERT_EQ(horizon(p), c.T);
  ASSERT_EQ(state_dim(p), 30);
  ASSERT_EQ(action_dim(p), 6);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(6, 6);
  for (int t = 0; t < c.T; ++t) {
    EXPECT_LT((p.pol_covar[t] - c.init_var * I).norm(), 1e-15) << "t=" << t;
    EXPECT_LT((p.inv_pol_covar[t] - I / c.init_var).norm(), 1e-10) << "t=" << t;
    EXPECT_LT((p.chol_pol_covar[t] - std::sqrt(c.init_var) * I).norm(), 1e-15) << "t=" << t;
    // Mean action at the start state.
    EXPECT_LT((p.K[t] * c.x0 + p.k[t]).norm(), 1e-10) << "t=" << t;
  }
}

TEST(InitController, CovarianceIsRequestedAndMeanActionAtStartIsZero) {
  std::mt19937_64 rng(51);
  const InitControllerConfig c = ur10_config(rng);
  LinearGaussianPolicy p;
  ASSERT_EQ(init_lqr_controller(c, &p), Status::kOk);
  expect_requested_covariance_and_zero_mean(c, p);
  // Displaced joints are pulled back: the mean increment opposes the displacement.
  Eigen::VectorXd x = c.x0;
  x.head(6) += 0.1 * Eigen::VectorXd::Ones(6);
  const Eigen::VectorXd u = p.K[0] * x + p.k[0];
  for (int j = 0; j < 6; ++j) EXPECT_LT(u(j), 0.0) << "joint " << j;
}

TEST(InitController, WithPointJacobian) {
  std::mt19937_64 rng(52);
  InitControllerConfig c = ur10_config(rng);
  c.point_offsets = {12, 15, 18};
  c.point_velocity_offsets = {21, 24, 27};
  c.point_jacobian = testing::random_matrix(9, 6, rng, 0.5);
  c.init_var = 0.004;
  LinearGaussianPolicy p;
  ASSERT_EQ(init_lqr_controller(c, &p), Status::kOk);
  expect_requested_covariance_and_zero_mean(c, p);
}

TEST(InitController, RejectsBadConfig) {
  std::mt19937_64 rng(53);
  InitControllerConfig c = ur10_config(rng);
  LinearGaussianPolicy p;
  c.init_var = 0.0;
  EXPECT_EQ(init_lqr_controller(c, &p), Status::kInvalidInput);
  c = ur10_config(rng);
  c.qd_offset = 28;  // qd would run past dX
  EXPECT_EQ(init_lqr_controller(c, &p), Status::kInvalidInput);
  c = ur10_config(rng);
  c.point_offsets = {12};
  c.point_velocity_offsets = {21};
  c.point_jacobian = Eigen::MatrixXd::Zero(6, 6);  // needs 3×6 for one point
  EXPECT_EQ(init_lqr_controller(c, &p), Status::kInvalidInput);
}

}  // namespace
}  // namespace gpsplace::gps
