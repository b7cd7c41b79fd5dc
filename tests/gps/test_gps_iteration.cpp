// End to end on a toy plant: the GPS trajectory-optimisation loop (sample → fit dynamics with
// the GMM prior → expand the placement cost → KL-constrained LQG → adapt the step) drives a
// position-servoed point to its target.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "gps/cost_expansion.hpp"
#include "gps/cost_placement.hpp"
#include "gps/dynamics_fit.hpp"
#include "gps/dynamics_prior_gmm.hpp"
#include "gps/init_controller.hpp"
#include "gps/step_adjust.hpp"
#include "gps/time_weights.hpp"
#include "gps/traj_opt_kl.hpp"
#include "linear_system_fixture.hpp"

namespace gpsplace::gps {
namespace {

constexpr int kHorizon = 10, kStateDim = 6, kActionDim = 3, kSamples = 5;
constexpr double kDt = 0.1;

// x = (p, ṗ): the commanded increment moves the point, p' = p + u, ṗ' = u/dt, plus noise.
LinearGaussianDynamics servo_plant() {
  LinearGaussianDynamics d;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(kStateDim, kStateDim + kActionDim);
  F.topLeftCorner(3, 3).setIdentity();
  F.block(0, kStateDim, 3, 3).setIdentity();
  F.block(3, kStateDim, 3, 3) = Eigen::MatrixXd::Identity(3, 3) / kDt;
  d.Fm.assign(kHorizon, F);
  d.fv.assign(kHorizon, Eigen::VectorXd::Zero(kStateDim));
  d.dyn_covar.assign(kHorizon, 1e-6 * Eigen::MatrixXd::Identity(kStateDim, kStateDim));
  d.x0mu = Eigen::VectorXd::Zero(kStateDim);
  d.x0sigma = 1e-6 * Eigen::MatrixXd::Identity(kStateDim, kStateDim);
  return d;
}

double mean_final_distance(const SampleBatch& batch, const Eigen::Vector3d& target) {
  double sum = 0.0;
  for (const Eigen::MatrixXd& X : batch.X) sum += (X.row(kHorizon - 1).head<3>().transpose() - target).norm();
  return sum / static_cast<double>(batch.X.size());
}

TEST(GpsIteration, TrajectoryOptimisationLoopReachesTarget) {
  std::mt19937_64 rng(61);
  const LinearGaussianDynamics plant = servo_plant();
  const Eigen::Vector3d target(0.3, -0.2, 0.1);  // m, 0.37 m from the start

  PlacementCostConfig cost_config;
  cost_config.point_offsets = {0};
  cost_config.targets = {target};
  cost_config.time_weights = time_weights(TimeWeightMode::kPaper, kHorizon, 10.0);

  InitControllerConfig init;
  init.T = kHorizon;
  init.dU = kActionDim;
  init.dt = kDt;
  init.x0 = plant.x0mu;
  init.q_offset = 0;
  init.qd_offset = 3;
  init.init_var = 0.01;  // m² here: the action is a point increment
  LinearGaussianPolicy policy;
  ASSERT_EQ(init_lqr_controller(init, &policy), Status::kOk);

  DynamicsPriorGmm prior = make_dynamics_prior(DynamicsPriorGmmConfig{}, kStateDim, kActionDim);
  double step_mult = 1.0, eta = 1.0;
  LinearGaussianDynamics prev_dynamics;
  QuadraticCost prev_cost;
  LinearGaussianPolicy prev_policy;
  double first_distance = 0.0, late_distance_sum = 0.0;  // late: the last three iterations
  const int iterations = 8;
  for (int it = 0; it < iterations; ++it) {
    const SampleBatch batch = testing::rollouts(plant, policy, kSamples, rng);
    const double distance = mean_final_distance(batch, target);
    if (it == 0) first_distance = distance;
    if (it >= iterations - 3) late_distance_sum += distance;

    ASSERT_EQ(update_dynamics_prior(batch, 1, &prior), Status::kOk);
    LinearGaussianDynamics dynamics;
    ASSERT_EQ(fit_dynamics(batch, &prior, DynamicsFitConfig{}, &dynamics), Status::kOk);
    std::vector<CostDerivatives> derivs(kSamples);
    for (int n = 0; n < kSamples; ++n) {
      ASSERT_EQ(placement_cost_derivatives(cost_config, batch.X[n], batch.U[n], &derivs[n]), Status::kOk);
    }
    QuadraticCost cost;
    ASSERT_EQ(expand_cost_about_samples(batch, derivs, &cost), Status::kOk);

    if (it > 0) {
      Eigen::VectorXd previous, predicted, actual;
      ASSERT_EQ(expected_trajectory_cost(prev_dynamics, prev_policy, prev_cost, &previous), Status::kOk);
      ASSERT_EQ(expected_trajectory_cost(prev_dynamics, policy, prev_cost, &predicted), Status::kOk);
      ASSERT_EQ(expected_trajectory_cost(dynamics, policy, cost, &actual), Status::kOk);
      step_mult = adjust_step_mult(step_mult, previous.sum(), predicted.sum(), actual.sum(),
                                   StepAdjustConfig{}).new_step_mult;
    }
    KlTrajOptResult result;
    ASSERT_EQ(optimize_trajectory_kl(dynamics, cost, policy, step_mult, eta, KlTrajOptConfig{}, &result),
              Status::kOk);
    EXPECT_NE(result.outcome, DualOutcome::kEtaAtMaximum) << "iteration " << it;
    eta = result.eta;
    prev_dynamics = dynamics;
    prev_cost = cost;
    prev_policy = policy;
    policy = result.backward.policy;
  }
  // The exploration noise of the max-entropy controllers keeps a few cm of spread; the mean
  // final distance falls from ≈ 0.46 m to ≈ 0.03 m over 8 iterations with this seed.
  const double late_distance = late_distance_sum / 3.0;
  EXPECT_GT(first_distance, 0.25);
  EXPECT_LT(late_distance, 0.15 * first_distance) << "first " << first_distance << " m, late " << late_distance << " m";
}

}  // namespace
}  // namespace gpsplace::gps
