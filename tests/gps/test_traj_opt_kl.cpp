#include "gps/traj_opt_kl.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "gps/step_adjust.hpp"
#include "gps/trajectory_kl.hpp"
#include "linear_system_fixture.hpp"

namespace gpsplace::gps {
namespace {

struct Problem {
  LinearGaussianDynamics dynamics;
  QuadraticCost cost;
  LinearGaussianPolicy previous;
};

Problem make_problem(std::uint64_t seed, int T = 10, int dX = 4, int dU = 2) {
  std::mt19937_64 rng(seed);
  Problem p;
  p.dynamics = testing::random_dynamics(T, dX, dU, rng);
  p.cost = testing::random_convex_cost(T, dX, dU, rng);
  p.previous = testing::random_policy(T, dX, dU, rng, 0.1, 0.5);
  return p;
}

TEST(TrajOptKl, DualSearchMeetsKlConstraint) {
  for (std::uint64_t seed : {41u, 42u, 43u}) {
    const Problem p = make_problem(seed);
    for (double step_mult : {0.1, 1.0, 3.0}) {
      KlTrajOptConfig config;
      KlTrajOptResult r;
      ASSERT_EQ(optimize_trajectory_kl(p.dynamics, p.cost, p.previous, step_mult, 1.0, config, &r), Status::kOk);
      const double eps = config.base_kl_step * step_mult * horizon(p.dynamics);
      EXPECT_EQ(r.outcome, DualOutcome::kConverged) << dual_outcome_name(r.outcome);
      EXPECT_DOUBLE_EQ(r.kl_step, eps);
      EXPECT_LE(std::abs(r.kl - eps), 0.1 * eps) << "seed " << seed << " mult " << step_mult;
      // The reported KL is that of the returned controller.
      Eigen::VectorXd kl;
      TrajectoryDistribution traj;
      ASSERT_EQ(lqg_forward(p.dynamics, r.backward.policy, &traj), Status::kOk);
      ASSERT_EQ(trajectory_kl(traj, r.backward.policy, p.previous, &kl), Status::kOk);
      EXPECT_NEAR(kl.sum(), r.kl, 1e-9 * r.kl);
      EXPECT_LE(r.iterations, config.max_iterations);
    }
  }
}

TEST(TrajOptKl, LargerStepImprovesExpectedCostMore) {
  const Problem p = make_problem(44);
  Eigen::VectorXd before, small_step, large_step;
  ASSERT_EQ(expected_trajectory_cost(p.dynamics, p.previous, p.cost, &before), Status::kOk);
  KlTrajOptResult small, large;
  ASSERT_EQ(optimize_trajectory_kl(p.dynamics, p.cost, p.previous, 0.1, 1.0, KlTrajOptConfig{}, &small), Status::kOk);
  ASSERT_EQ(optimize_trajectory_kl(p.dynamics, p.cost, p.previous, 2.0, 1.0, KlTrajOptConfig{}, &large), Status::kOk);
  ASSERT_EQ(expected_trajectory_cost(p.dynamics, small.backward.policy, p.cost, &small_step), Status::kOk);
  ASSERT_EQ(expected_trajectory_cost(p.dynamics, large.backward.policy, p.cost, &large_step), Status::kOk);
  EXPECT_LT(small_step.sum(), before.sum());
  EXPECT_LT(large_step.sum(), small_step.sum());
  EXPECT_LT(large.eta, small.eta);  // a looser trust region needs a smaller multiplier
}

TEST(TrajOptKl, InactiveConstraintStopsAtMinimumEta) {
  const Problem p = make_problem(45);
  KlTrajOptConfig config;
  config.base_kl_step = 1e6;  // far beyond any KL reachable at η_min
  config.min_eta = 1e-3;
  KlTrajOptResult r;
  ASSERT_EQ(optimize_trajectory_kl(p.dynamics, p.cost, p.previous, 1.0, 1.0, config, &r), Status::kOk);
  EXPECT_EQ(r.outcome, DualOutcome::kEtaAtMinimum);
  EXPECT_DOUBLE_EQ(r.eta, config.min_eta);
  EXPECT_LT(r.kl, r.kl_step);
}

TEST(TrajOptKl, RecoversFromNonPositiveDefiniteQuuByRaisingEta) {
  std::mt19937_64 rng(46);
  const int T = 6, dX = 3, dU = 2;
  Problem p;
  p.dynamics = testing::random_dynamics(T, dX, dU, rng);
  p.cost = testing::random_convex_cost(T, dX, dU, rng);
  // Make the action block indefinite: only a large enough η (weighting the previous
  // controller's precision) gives a PD Quu.
  for (Eigen::MatrixXd& Cm : p.cost.Cm) {
    Cm.bottomRightCorner(dU, dU) -= 3.0 * Eigen::MatrixXd::Identity(dU, dU);
  }
  p.previous = testing::random_policy(T, dX, dU, rng, 0.1, 0.05);
  KlTrajOptConfig config;
  KlTrajOptResult r;
  ASSERT_EQ(optimize_trajectory_kl(p.dynamics, p.cost, p.previous, 1.0, 1e-4, config, &r), Status::kOk);
  EXPECT_GT(r.failed_backward_passes, 0);
  EXPECT_NE(r.outcome, DualOutcome::kEtaAtMaximum);
  for (int t = 0; t < T; ++t) {
    EXPECT_TRUE(r.backward.policy.pol_covar[t].allFinite());
  }
}

TEST(TrajOptKl, RejectsBadArguments) {
  const Problem p = make_problem(47);
  KlTrajOptResult r;
  EXPECT_EQ(optimize_trajectory_kl(p.dynamics, p.cost, p.previous, 0.0, 1.0, KlTrajOptConfig{}, &r),
            Status::kInvalidInput);
  LinearGaussianPolicy short_policy = make_policy(3, 4, 2);
  EXPECT_EQ(optimize_trajectory_kl(p.dynamics, p.cost, short_policy, 1.0, 1.0, KlTrajOptConfig{}, &r),
            Status::kInvalidInput);
}

TEST(StepAdjust, FollowsPublicRuleWithClipping) {
  const StepAdjustConfig config;
  // Actual = predicted: the model says step much further; the change is clipped at 10.
  StepAdjustResult r = adjust_step_mult(0.5, 10.0, 8.0, 8.0, config);
  EXPECT_DOUBLE_EQ(r.predicted_improvement, 2.0);
  EXPECT_DOUBLE_EQ(r.actual_improvement, 2.0);
  EXPECT_DOUBLE_EQ(r.change, 10.0);
  EXPECT_DOUBLE_EQ(r.new_step_mult, 5.0);
  // Half the predicted improvement realised: 1/(2·0.5) = 1, step unchanged.
  r = adjust_step_mult(0.5, 10.0, 9.0, 9.5, config);
  EXPECT_DOUBLE_EQ(r.change, 1.0);
  EXPECT_DOUBLE_EQ(r.new_step_mult, 0.5);
  // A quarter realised: 1/(2·0.75) = 2/3.
  r = adjust_step_mult(0.5, 10.0, 9.0, 9.75, config);
  EXPECT_NEAR(r.change, 2.0 / 3.0, 1e-15);
  // Cost got worse: shrink by the minimum change, then respect min_step_mult.
  r = adjust_step_mult(0.05, 10.0, 9.0, 20.0, config);  // 1/(2·11) < 0.1
  EXPECT_DOUBLE_EQ(r.change, 0.1);
  EXPECT_DOUBLE_EQ(r.new_step_mult, config.min_step_mult);
  // And the upper bound.
  r = adjust_step_mult(4.0, 10.0, 8.0, 8.0, config);
  EXPECT_DOUBLE_EQ(r.new_step_mult, config.max_step_mult);
}

}  // namespace
}  // namespace gpsplace::gps
