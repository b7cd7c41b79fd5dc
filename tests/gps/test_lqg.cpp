#include "gps/lqg_backward.hpp"

#include <cmath>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "gps/lqg_forward.hpp"
#include "gps/trajectory_kl.hpp"
#include "linear_system_fixture.hpp"

namespace gpsplace::gps {
namespace {

// Independent finite-horizon discrete Riccati recursion in textbook form, for the cost
// ½ xᵀQx + xᵀSu + ½ uᵀRu + qᵀx + rᵀu and x' = A x + B u + c:
//   H = R + BᵀPB,  G = Sᵀ + BᵀPA,  h = r + Bᵀ(p + Pc),  K = −H⁻¹G,  k = −H⁻¹h,
//   P ← Q + AᵀPA − GᵀH⁻¹G,  p ← q + Aᵀ(p + Pc) − GᵀH⁻¹h   (inverses by full-pivot LU).
void riccati(const LinearGaussianDynamics& d, const QuadraticCost& cost, std::vector<Eigen::MatrixXd>* K,
             std::vector<Eigen::VectorXd>* k, std::vector<Eigen::MatrixXd>* H_out) {
  const int T = horizon(d), dX = state_dim(d), dU = action_dim(d);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(dX, dX);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(dX);
  K->assign(T, Eigen::MatrixXd());
  k->assign(T, Eigen::VectorXd());
  H_out->assign(T, Eigen::MatrixXd());
  for (int t = T - 1; t >= 0; --t) {
    const Eigen::MatrixXd A = d.Fm[t].leftCols(dX), B = d.Fm[t].rightCols(dU);
    const Eigen::MatrixXd Q = cost.Cm[t].topLeftCorner(dX, dX), R = cost.Cm[t].bottomRightCorner(dU, dU);
    const Eigen::MatrixXd S = cost.Cm[t].topRightCorner(dX, dU);
    const Eigen::VectorXd q = cost.cv[t].head(dX), r = cost.cv[t].tail(dU);
    const Eigen::MatrixXd H = R + B.transpose() * P * B;
    const Eigen::MatrixXd G = S.transpose() + B.transpose() * P * A;
    const Eigen::VectorXd h = r + B.transpose() * (p + P * d.fv[t]);
    const Eigen::MatrixXd Hinv = H.fullPivLu().inverse();
    (*K)[t] = -Hinv * G;
    (*k)[t] = -Hinv * h;
    (*H_out)[t] = H;
    const Eigen::VectorXd p_new = q + A.transpose() * (p + P * d.fv[t]) - G.transpose() * Hinv * h;
    P = Q + A.transpose() * P * A - G.transpose() * Hinv * G;
    P = 0.5 * (P + P.transpose());
    p = p_new;
  }
}

TEST(LqgBackward, EqualsRiccatiWithoutKlTerm) {
  std::mt19937_64 rng(31);
  const int T = 8, dX = 4, dU = 2;
  const LinearGaussianDynamics d = testing::random_dynamics(T, dX, dU, rng);
  const QuadraticCost cost = testing::random_convex_cost(T, dX, dU, rng);
  std::vector<Eigen::MatrixXd> K, H;
  std::vector<Eigen::VectorXd> k;
  riccati(d, cost, &K, &k, &H);
  LqgBackwardResult out;
  ASSERT_EQ(lqg_backward(d, cost, &out), Status::kOk);
  for (int t = 0; t < T; ++t) {
    EXPECT_LT((out.policy.K[t] - K[t]).norm(), 1e-9 * (1.0 + K[t].norm())) << "t=" << t;
    EXPECT_LT((out.policy.k[t] - k[t]).norm(), 1e-9 * (1.0 + k[t].norm())) << "t=" << t;
    EXPECT_LT((out.Quu[t] - H[t]).norm(), 1e-9 * H[t].norm()) << "t=" << t;
  }

  // η → 0 with the KL term present: cost/η dominates the previous-controller term, so the
  // gains approach Riccati's (the term is O(η) relative; η = 1e-7 ⇒ differences ~1e-6).
  const LinearGaussianPolicy previous = testing::random_policy(T, dX, dU, rng, 0.3, 1.0);
  QuadraticCost augmented;
  ASSERT_EQ(kl_augmented_cost(cost, previous, 1e-7, &augmented), Status::kOk);
  LqgBackwardResult near_zero;
  ASSERT_EQ(lqg_backward(d, augmented, &near_zero), Status::kOk);
  for (int t = 0; t < T; ++t) {
    EXPECT_LT((near_zero.policy.K[t] - K[t]).norm(), 1e-4 * (1.0 + K[t].norm())) << "t=" << t;
    EXPECT_LT((near_zero.policy.k[t] - k[t]).norm(), 1e-4 * (1.0 + k[t].norm())) << "t=" << t;
    // Quu = H/η + (terms of order 1): the covariance is ≈ η H⁻¹.
    const Eigen::MatrixXd expected_cov = 1e-7 * H[t].inverse();
    EXPECT_LT((near_zero.policy.pol_covar[t] - expected_cov).norm(), 1e-4 * expected_cov.norm()) << "t=" << t;
  }
}

TEST(LqgBackward, CovarianceIsInverseOfQuu) {
  std::mt19937_64 rng(32);
  const int T = 6, dX = 3, dU = 3;
  const LinearGaussianDynamics d = testing::random_dynamics(T, dX, dU, rng);
  const QuadraticCost cost = testing::random_convex_cost(T, dX, dU, rng);
  const LinearGaussianPolicy previous = testing::random_policy(T, dX, dU, rng, 0.3, 0.5);
  QuadraticCost augmented;
  ASSERT_EQ(kl_augmented_cost(cost, previous, 2.0, &augmented), Status::kOk);
  LqgBackwardResult out;
  ASSERT_EQ(lqg_backward(d, augmented, &out), Status::kOk);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(dU, dU);
  for (int t = 0; t < T; ++t) {
    EXPECT_LT((out.policy.pol_covar[t] * out.Quu[t] - I).norm(), 1e-10);
    EXPECT_LT((out.policy.inv_pol_covar[t] - out.Quu[t]).norm(), 1e-12 * out.Quu[t].norm());
    const Eigen::MatrixXd& L = out.policy.chol_pol_covar[t];
    EXPECT_LT((L * L.transpose() - out.policy.pol_covar[t]).norm(), 1e-12 * out.policy.pol_covar[t].norm());
    EXPECT_EQ(L.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm(), 0.0);
    // K = −Quu⁻¹ Qux, k = −Quu⁻¹ qu (eq. 5).
    EXPECT_LT((out.Quu[t] * out.policy.K[t] + out.Qux[t]).norm(), 1e-10 * (1.0 + out.Qux[t].norm()));
    EXPECT_LT((out.Quu[t] * out.policy.k[t] + out.qu[t]).norm(), 1e-10 * (1.0 + out.qu[t].norm()));
  }
}

TEST(LqgBackward, NonPositiveDefiniteQuuReturnsStatusAndLargerEtaFixesIt) {
  std::mt19937_64 rng(33);
  const int T = 5, dX = 3, dU = 2;
  const LinearGaussianDynamics d = testing::random_dynamics(T, dX, dU, rng);
  // Concave in u (Cuu = −I), convex in x, no cross term: Quu = −I/η + P + BᵀVB.
  QuadraticCost cost;
  for (int t = 0; t < T; ++t) {
    Eigen::MatrixXd Cm = Eigen::MatrixXd::Zero(dX + dU, dX + dU);
    Cm.topLeftCorner(dX, dX) = 0.1 * Eigen::MatrixXd::Identity(dX, dX);
    Cm.bottomRightCorner(dU, dU) = -Eigen::MatrixXd::Identity(dU, dU);
    cost.Cm.push_back(Cm);
    cost.cv.push_back(Eigen::VectorXd::Zero(dX + dU));
  }
  cost.cc = Eigen::VectorXd::Zero(T);
  const LinearGaussianPolicy previous = make_policy(T, dX, dU);  // K = 0, P = I
  QuadraticCost small_eta, large_eta;
  ASSERT_EQ(kl_augmented_cost(cost, previous, 0.1, &small_eta), Status::kOk);
  ASSERT_EQ(kl_augmented_cost(cost, previous, 100.0, &large_eta), Status::kOk);
  LqgBackwardResult out;
  EXPECT_EQ(lqg_backward(d, small_eta, &out), Status::kNotPositiveDefinite);
  EXPECT_EQ(out.failed_step, T - 1);
  EXPECT_EQ(lqg_backward(d, large_eta, &out), Status::kOk);
  EXPECT_EQ(out.failed_step, -1);
}

TEST(LqgForward, MatchesMonteCarloRollouts) {
  std::mt19937_64 rng(34);
  const int T = 6, dX = 3, dU = 2, M = 40000;
  const LinearGaussianDynamics d = testing::random_dynamics(T, dX, dU, rng, 0.1);
  const LinearGaussianPolicy policy = testing::random_policy(T, dX, dU, rng, 0.3, 0.2);
  TrajectoryDistribution traj;
  ASSERT_EQ(lqg_forward(d, policy, &traj), Status::kOk);
  const SampleBatch batch = testing::rollouts(d, policy, M, rng);
  for (int t = 0; t < T; ++t) {
    Eigen::MatrixXd Y(M, dX + dU);
    for (int n = 0; n < M; ++n) Y.row(n) << batch.X[n].row(t), batch.U[n].row(t);
    const Eigen::VectorXd mean = Y.colwise().mean().transpose();
    const Eigen::MatrixXd diff = Y.rowwise() - mean.transpose();
    const Eigen::MatrixXd cov = diff.transpose() * diff / (M - 1);
    const Eigen::MatrixXd& S = traj.sigma[t];
    for (int i = 0; i < dX + dU; ++i) {
      // 5 standard errors: mean σ_i/√M, covariance √((S_ii S_jj + S_ij²)/M).
      EXPECT_NEAR(mean(i), traj.mu[t](i), 5.0 * std::sqrt(S(i, i) / M)) << "t=" << t << " i=" << i;
      for (int j = 0; j < dX + dU; ++j) {
        EXPECT_NEAR(cov(i, j), S(i, j), 5.0 * std::sqrt((S(i, i) * S(j, j) + S(i, j) * S(i, j)) / M))
            << "t=" << t << " i=" << i << " j=" << j;
      }
    }
  }
}

TEST(TrajectoryKl, MatchesMonteCarloEstimateAndVanishesForSamePolicy) {
  std::mt19937_64 rng(35);
  const int T = 5, dX = 3, dU = 2, M = 40000;
  const LinearGaussianDynamics d = testing::random_dynamics(T, dX, dU, rng, 0.1);
  const LinearGaussianPolicy p_new = testing::random_policy(T, dX, dU, rng, 0.3, 0.3);
  LinearGaussianPolicy p_old = testing::random_policy(T, dX, dU, rng, 0.3, 0.5);
  for (int t = 0; t < T; ++t) {
    set_policy_covariance(t, testing::random_spd(dU, rng, 0.7, 0.2), &p_old);
  }
  TrajectoryDistribution traj;
  ASSERT_EQ(lqg_forward(d, p_new, &traj), Status::kOk);
  Eigen::VectorXd kl;
  ASSERT_EQ(trajectory_kl(traj, p_new, p_old, &kl), Status::kOk);

  // Monte-Carlo: mean of Σ_t [log p_new(u|x) − log p_old(u|x)] over rollouts of p_new.
  auto log_density = [](const LinearGaussianPolicy& p, int t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
    const Eigen::VectorXd r = u - p.K[t] * x - p.k[t];
    const Eigen::VectorXd z = p.chol_pol_covar[t].triangularView<Eigen::Lower>().solve(r);
    return -0.5 * z.squaredNorm() - p.chol_pol_covar[t].diagonal().array().log().sum();
  };
  const SampleBatch batch = testing::rollouts(d, p_new, M, rng);
  double sum = 0.0, sum_sq = 0.0;
  for (int n = 0; n < M; ++n) {
    double v = 0.0;
    for (int t = 0; t < T; ++t) {
      const Eigen::VectorXd x = batch.X[n].row(t).transpose(), u = batch.U[n].row(t).transpose();
      v += log_density(p_new, t, x, u) - log_density(p_old, t, x, u);
    }
    sum += v;
    sum_sq += v * v;
  }
  const double mc = sum / M;
  const double se = std::sqrt((sum_sq / M - mc * mc) / M);
  EXPECT_GT(kl.sum(), 0.1);
  EXPECT_NEAR(kl.sum(), mc, 5.0 * se);

  Eigen::VectorXd self;
  ASSERT_EQ(trajectory_kl(traj, p_new, p_new, &self), Status::kOk);
  EXPECT_LT(self.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(LqgForward, ExpectedCostMatchesMonteCarlo) {
  std::mt19937_64 rng(36);
  const int T = 5, dX = 3, dU = 2, M = 40000;
  const LinearGaussianDynamics d = testing::random_dynamics(T, dX, dU, rng, 0.1);
  const LinearGaussianPolicy policy = testing::random_policy(T, dX, dU, rng, 0.3, 0.2);
  QuadraticCost cost = testing::random_convex_cost(T, dX, dU, rng);
  cost.cc.setConstant(0.3);
  Eigen::VectorXd per_step;
  ASSERT_EQ(expected_trajectory_cost(d, policy, cost, &per_step), Status::kOk);
  const SampleBatch batch = testing::rollouts(d, policy, M, rng);
  double sum = 0.0, sum_sq = 0.0;
  for (int n = 0; n < M; ++n) {
    double c = 0.0;
    for (int t = 0; t < T; ++t) {
      Eigen::VectorXd y(dX + dU);
      y << batch.X[n].row(t).transpose(), batch.U[n].row(t).transpose();
      c += 0.5 * y.dot(cost.Cm[t] * y) + y.dot(cost.cv[t]) + cost.cc(t);
    }
    sum += c;
    sum_sq += c * c;
  }
  const double mc = sum / M;
  EXPECT_NEAR(per_step.sum(), mc, 5.0 * std::sqrt((sum_sq / M - mc * mc) / M));
}

}  // namespace
}  // namespace gpsplace::gps
