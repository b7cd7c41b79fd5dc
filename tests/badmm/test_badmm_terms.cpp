// BADMM's cost terms against their definition by finite differences, the reduction to the
// plain KL step, the multiplier and policy-weight updates, the policy target, and the policy
// linearisation on exactly linear data.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "gps/lqg_backward.hpp"
#include "train/badmm_cost.hpp"
#include "train/badmm_dual.hpp"
#include "train/badmm_policy_linearisation.hpp"

namespace gpsplace::host {
namespace {

constexpr int kX = 4, kU = 2, kT = 3;

Eigen::MatrixXd random_spd(std::mt19937_64& rng, int n) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  return A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n);
}

Eigen::MatrixXd random_matrix(std::mt19937_64& rng, int r, int c) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(r, c);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  return A;
}

gps::LinearGaussianPolicy random_policy(std::mt19937_64& rng) {
  gps::LinearGaussianPolicy p = gps::make_policy(kT, kX, kU);
  for (int t = 0; t < kT; ++t) {
    p.K[t] = random_matrix(rng, kU, kX);
    p.k[t] = random_matrix(rng, kU, 1);
    EXPECT_EQ(gps::set_policy_covariance(t, random_spd(rng, kU) * 0.1, &p), gps::Status::kOk);
  }
  return p;
}

gps::QuadraticCost random_cost(std::mt19937_64& rng) {
  gps::QuadraticCost c;
  for (int t = 0; t < kT; ++t) {
    c.Cm.push_back(random_spd(rng, kX + kU));
    c.cv.push_back(random_matrix(rng, kX + kU, 1));
  }
  c.cc = random_matrix(rng, kT, 1);
  return c;
}

// −log N(u; Gx + g, P⁻¹) without its normalising constant.
double nll(const gps::LinearGaussianPolicy& q, int t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  const Eigen::VectorXd r = u - q.K[t] * x - q.k[t];
  return 0.5 * r.dot(q.inv_pol_covar[t] * r);
}

// The definition in badmm_cost.hpp, evaluated directly.
double direct_cost(const gps::QuadraticCost& task, const gps::LinearGaussianPolicy& prev, const BadmmPolicyTerms& terms,
                   double eta, int t, const Eigen::VectorXd& y) {
  const Eigen::VectorXd x = y.head(kX), u = y.tail(kU);
  const double l = 0.5 * y.dot(task.Cm[t] * y) + y.dot(task.cv[t]) + task.cc(t);
  const double lagrange = terms.lambda_mean[t].dot(u) + u.dot(terms.lambda_gain[t] * x);
  const double nu = terms.policy_weight(t);
  return (l + lagrange + eta * nll(prev, t, x, u) + nu * nll(terms.policy_linearisation, t, x, u)) / (eta + nu);
}

double quadratic(const gps::QuadraticCost& c, int t, const Eigen::VectorXd& y) {
  return 0.5 * y.dot(c.Cm[t] * y) + y.dot(c.cv[t]) + c.cc(t);
}

BadmmPolicyTerms random_terms(std::mt19937_64& rng) {
  BadmmPolicyTerms terms = make_badmm_terms(kT, kX, kU, kT, 0.0);
  terms.policy_linearisation = random_policy(rng);
  for (int t = 0; t < kT; ++t) {
    terms.lambda_mean[t] = random_matrix(rng, kU, 1);
    terms.lambda_gain[t] = random_matrix(rng, kU, kX);
    terms.policy_weight(t) = 0.5 + t;
  }
  return terms;
}

TEST(BadmmCost, MatchesItsDefinitionByFiniteDifferences) {
  std::mt19937_64 rng(3);
  const gps::QuadraticCost task = random_cost(rng);
  const gps::LinearGaussianPolicy prev = random_policy(rng);
  const BadmmPolicyTerms terms = random_terms(rng);
  const double eta = 2.5;
  gps::QuadraticCost aug;
  ASSERT_EQ(badmm_augmented_cost(task, prev, terms, eta, &aug), gps::Status::kOk);
  const double h = 1e-4;
  for (int t = 0; t < kT; ++t) {
    const Eigen::VectorXd y = random_matrix(rng, kX + kU, 1);
    // Value: equal up to the dropped normalising constants, which here are none (the quadratic
    // carries ½ gᵀPg in cc), so equal outright.
    EXPECT_NEAR(quadratic(aug, t, y), direct_cost(task, prev, terms, eta, t, y), 1e-9);
    Eigen::VectorXd grad(kX + kU);
    Eigen::MatrixXd hess(kX + kU, kX + kU);
    for (int i = 0; i < kX + kU; ++i) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(kX + kU);
      e(i) = h;
      grad(i) = (direct_cost(task, prev, terms, eta, t, y + e) - direct_cost(task, prev, terms, eta, t, y - e)) / (2 * h);
      for (int j = 0; j < kX + kU; ++j) {
        Eigen::VectorXd f = Eigen::VectorXd::Zero(kX + kU);
        f(j) = h;
        hess(i, j) = (direct_cost(task, prev, terms, eta, t, y + e + f) - direct_cost(task, prev, terms, eta, t, y + e - f) -
                      direct_cost(task, prev, terms, eta, t, y - e + f) + direct_cost(task, prev, terms, eta, t, y - e - f)) /
                     (4 * h * h);
      }
    }
    EXPECT_LT((aug.Cm[t] * y + aug.cv[t] - grad).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((aug.Cm[t] - hess).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_LT((aug.Cm[t] - aug.Cm[t].transpose()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(BadmmCost, WithoutPolicyTermsIsThePlainKlStep) {
  std::mt19937_64 rng(5);
  const gps::QuadraticCost task = random_cost(rng);
  const gps::LinearGaussianPolicy prev = random_policy(rng);
  BadmmPolicyTerms terms = make_badmm_terms(kT, kX, kU, kT, 0.0);
  terms.policy_linearisation = random_policy(rng);  // ignored at ν = 0
  gps::QuadraticCost a, b;
  ASSERT_EQ(badmm_augmented_cost(task, prev, terms, 0.7, &a), gps::Status::kOk);
  ASSERT_EQ(gps::kl_augmented_cost(task, prev, 0.7, &b), gps::Status::kOk);
  for (int t = 0; t < kT; ++t) {
    EXPECT_LT((a.Cm[t] - b.Cm[t]).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((a.cv[t] - b.cv[t]).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(a.cc(t), b.cc(t), 1e-12);
  }
  EXPECT_EQ(badmm_augmented_cost(task, prev, terms, 0.0, &a), gps::Status::kInvalidInput);
}

TEST(BadmmCost, PositiveMultiplierLowersTheControllersMean) {
  // One step, no dynamics coupling: the minimiser over u of the augmented cost at fixed x is
  // u* = −Quu⁻¹ (Qux x + qu); a positive λ must lower it by Quu⁻¹ λ / (η + ν).
  std::mt19937_64 rng(9);
  const gps::QuadraticCost task = random_cost(rng);
  const gps::LinearGaussianPolicy prev = random_policy(rng);
  BadmmPolicyTerms terms = make_badmm_terms(kT, kX, kU, kT, 0.0);
  gps::QuadraticCost a, b;
  ASSERT_EQ(badmm_augmented_cost(task, prev, terms, 1.0, &a), gps::Status::kOk);
  terms.lambda_mean[0] = Eigen::VectorXd::Constant(kU, 0.3);
  ASSERT_EQ(badmm_augmented_cost(task, prev, terms, 1.0, &b), gps::Status::kOk);
  const Eigen::VectorXd x = random_matrix(rng, kX, 1);
  auto argmin_u = [&](const gps::QuadraticCost& c) {
    const Eigen::MatrixXd Quu = c.Cm[0].bottomRightCorner(kU, kU);
    return Eigen::VectorXd(-Quu.ldlt().solve(c.Cm[0].bottomLeftCorner(kU, kX) * x + c.cv[0].tail(kU)));
  };
  const Eigen::MatrixXd Quu = a.Cm[0].bottomRightCorner(kU, kU);
  const Eigen::VectorXd shift = argmin_u(b) - argmin_u(a);
  EXPECT_LT((shift + Quu.ldlt().solve(terms.lambda_mean[0])).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(BadmmDual, MultiplierStepIsRateTimesWeightTimesPrecisionTimesMeanMismatch) {
  std::mt19937_64 rng(11);
  const gps::LinearGaussianPolicy controller = random_policy(rng);
  BadmmPolicyTerms terms = make_badmm_terms(kT, kX, kU, kT - 1, 0.5);  // last step: no action
  std::vector<Eigen::MatrixXd> precision;
  for (int t = 0; t < kT; ++t) precision.push_back(random_spd(rng, kU));
  std::vector<Eigen::MatrixXd> X, pol;
  for (int s = 0; s < 3; ++s) {
    X.push_back(random_matrix(rng, kT, kX));
    pol.push_back(random_matrix(rng, kT - 1, kU));
  }
  BadmmDualConfig config;
  config.policy_dual_rate = 0.2;
  update_badmm_multipliers(controller, precision, X, pol, kT - 1, config, &terms);
  for (int t = 0; t < kT - 1; ++t) {
    Eigen::VectorXd mismatch = Eigen::VectorXd::Zero(kU);
    for (int s = 0; s < 3; ++s)
      mismatch += controller.K[t] * X[s].row(t).transpose() + controller.k[t] - pol[s].row(t).transpose();
    mismatch /= 3.0;
    EXPECT_LT((terms.lambda_mean[t] - 0.2 * 0.5 * precision[t] * mismatch).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_TRUE(terms.lambda_gain[t].isZero(0.0));  // gain rate 0 by default
  }
  EXPECT_TRUE(terms.lambda_mean[kT - 1].isZero(0.0));
  // A second identical step doubles λ (the multiplier integrates the mismatch).
  const Eigen::VectorXd once = terms.lambda_mean[0];
  update_badmm_multipliers(controller, precision, X, pol, kT - 1, config, &terms);
  EXPECT_LT((terms.lambda_mean[0] - 2.0 * once).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(BadmmDual, PolicyWeightDualStepAndClamp) {
  BadmmPolicyTerms terms = make_badmm_terms(kT, kX, kU, kT - 1, 0.01);
  EXPECT_DOUBLE_EQ(terms.policy_weight(kT - 1), 0.0);
  BadmmDualConfig config;
  config.lg_step_schedule = {10.0, 1.0};
  config.max_weight = 5.0;
  Eigen::VectorXd kl(kT);
  kl << 0.1, 2.0, 7.0;
  update_policy_weights(kl, 0, kT - 1, config, &terms);
  EXPECT_NEAR(terms.policy_weight(0), 0.01 + 1.0, 1e-12);
  EXPECT_NEAR(terms.policy_weight(1), 5.0, 1e-12);  // clamped
  EXPECT_DOUBLE_EQ(terms.policy_weight(2), 0.0);    // no action at the last step
  update_policy_weights(kl, 7, kT - 1, config, &terms);  // the schedule's last entry repeats
  EXPECT_NEAR(terms.policy_weight(0), 0.01 + 1.0 + 0.1, 1e-12);
}

TEST(BadmmDual, PolicyTargetMinimisesThePolicysLagrangian) {
  std::mt19937_64 rng(13);
  const Eigen::MatrixXd Q = random_spd(rng, kU);
  const Eigen::VectorXd mu = random_matrix(rng, kU, 1), lambda = random_matrix(rng, kU, 1);
  const double nu = 0.8;
  const Eigen::VectorXd target = badmm_policy_target(mu, Q, lambda, nu);
  // Gradient of −λᵀa + ν ½ (a − μ)ᵀ Q (a − μ) vanishes at the target.
  EXPECT_LT((-lambda + nu * Q * (target - mu)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(badmm_policy_target(mu, Q, lambda, 0.0), mu);
}

TEST(BadmmPolicyTarget, ExecutableTargetIsClampedPerJointToTheIncrementLimit) {
  Eigen::VectorXd mu(3);
  mu << 0.5, -0.02, -3.0;  // rad per step: joints 0 and 2 beyond the limit, joint 1 inside
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(3, 3) * 100.0;
  const Eigen::VectorXd lambda = Eigen::VectorXd::Zero(3);
  Eigen::VectorXd limit(3);
  limit << 0.1, 0.1, 0.05;
  const Eigen::VectorXd target = executable_policy_target(mu, Q, lambda, 1e-3, limit);
  EXPECT_DOUBLE_EQ(target(0), 0.1);
  EXPECT_DOUBLE_EQ(target(1), -0.02);
  EXPECT_DOUBLE_EQ(target(2), -0.05);
  // Inside the limits it is the BADMM target itself, multipliers included.
  Eigen::VectorXd small(3);
  small << 0.01, -0.02, 0.0;
  Eigen::VectorXd lam(3);
  lam << 1e-3, 0.0, -1e-3;
  EXPECT_TRUE(executable_policy_target(small, Q, lam, 1.0, limit).isApprox(badmm_policy_target(small, Q, lam, 1.0)));
}

TEST(PolicyLinearisation, RecoversAnExactlyLinearPolicy) {
  std::mt19937_64 rng(17);
  const int N = 60, T = 4;
  const Eigen::MatrixXd G = random_matrix(rng, kU, kX);
  const Eigen::VectorXd g = random_matrix(rng, kU, 1);
  std::vector<Eigen::MatrixXd> X, A;
  for (int s = 0; s < N; ++s) {
    Eigen::MatrixXd x = random_matrix(rng, T + 1, kX);
    Eigen::MatrixXd a(T, kU);
    for (int t = 0; t < T; ++t) a.row(t) = (G * x.row(t).transpose() + g).transpose();
    X.push_back(x);
    A.push_back(a);
  }
  const Eigen::MatrixXd sigma_pi = 0.01 * Eigen::MatrixXd::Identity(kU, kU);
  PolicyLinearisationConfig config;
  config.prior_pseudo_counts = 5.0;
  gps::LinearGaussianPolicy lin;
  ASSERT_EQ(fit_policy_linearisation(X, A, sigma_pi, config, T + 1, &lin), gps::Status::kOk);
  ASSERT_EQ(gps::horizon(lin), T + 1);
  for (int t = 0; t < T; ++t) {
    EXPECT_LT((lin.K[t] - G).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_LT((lin.k[t] - g).cwiseAbs().maxCoeff(), 1e-3);
    // No residual: the covariance is the network's.
    EXPECT_LT((lin.pol_covar[t] - sigma_pi).cwiseAbs().maxCoeff(), 1e-4);
  }
  EXPECT_EQ(lin.K[T], lin.K[T - 1]);
  std::vector<Eigen::MatrixXd> short_actions = {A[0]};
  EXPECT_EQ(fit_policy_linearisation(X, short_actions, sigma_pi, config, T + 1, &lin), gps::Status::kInvalidInput);
}

}  // namespace
}  // namespace gpsplace::host
