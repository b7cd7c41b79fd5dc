// Benchmarks of the GPS mathematics at the UR10 size: T = 20, dX = 30, dU = 6, N = 5 samples
// per iteration, with 100 buffered trajectories (19 tuples each, ≈ 100 per time step) or the
// public default of 20 in the dynamics prior.
#include <random>

#include <benchmark/benchmark.h>

#include "gps/cost_expansion.hpp"
#include "gps/cost_placement.hpp"
#include "gps/dynamics_fit.hpp"
#include "gps/dynamics_prior_gmm.hpp"
#include "gps/init_controller.hpp"
#include "gps/time_weights.hpp"
#include "gps/traj_opt_kl.hpp"
#include "linear_system_fixture.hpp"

namespace gpsplace::gps {
namespace {

constexpr int kT = 20, kDX = 30, kDU = 6, kN = 5;

// A slightly nonlinear plant (tanh saturation on the state update) so that the mixture has
// structure to find; rollouts of a noisy random controller.
SampleBatch plant_rollouts(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::mt19937_64 model_rng(7);  // the same plant for every call
  const LinearGaussianDynamics lin = testing::random_dynamics(kT, kDX, kDU, model_rng, 0.02);
  const LinearGaussianPolicy policy = testing::random_policy(kT, kDX, kDU, model_rng, 0.05, 0.05);
  SampleBatch batch = testing::rollouts(lin, policy, count, rng);
  for (Eigen::MatrixXd& X : batch.X) X = X.array().tanh();
  return batch;
}

DynamicsPriorGmm filled_prior(int max_samples) {
  DynamicsPriorGmmConfig config;
  config.max_samples = max_samples;
  DynamicsPriorGmm prior = make_dynamics_prior(config, kDX, kDU);
  for (int i = 0; i * kN < max_samples; ++i) update_dynamics_prior(plant_rollouts(kN, 100 + i), 1, &prior);
  return prior;
}

// Refit of the mixture after a new batch (warm-started, as in training).
void BM_DynamicsPriorUpdate(benchmark::State& state) {
  const DynamicsPriorGmm base = filled_prior(static_cast<int>(state.range(0)));
  const SampleBatch batch = plant_rollouts(kN, 999);
  int iterations = 0;
  for (auto _ : state) {
    DynamicsPriorGmm prior = base;
    benchmark::DoNotOptimize(update_dynamics_prior(batch, 1, &prior));
    iterations = prior.last_fit.iterations;
  }
  state.counters["clusters"] = cluster_count(base.gmm);
  state.counters["em_iterations"] = iterations;
}
BENCHMARK(BM_DynamicsPriorUpdate)->Arg(20)->Arg(100)->Unit(benchmark::kMillisecond);

// Cold mixture fit (k-means++ seeding) of the full buffer.
void BM_DynamicsPriorColdFit(benchmark::State& state) {
  DynamicsPriorGmm base = filled_prior(static_cast<int>(state.range(0)));
  base.fitted = false;  // forces seeding instead of a warm start
  const SampleBatch batch = plant_rollouts(kN, 999);
  int iterations = 0;
  for (auto _ : state) {
    DynamicsPriorGmm prior = base;
    benchmark::DoNotOptimize(update_dynamics_prior(batch, 1, &prior));
    iterations = prior.last_fit.iterations;
  }
  state.counters["em_iterations"] = iterations;
}
BENCHMARK(BM_DynamicsPriorColdFit)->Arg(20)->Arg(100)->Unit(benchmark::kMillisecond);

// Per-step NIW posterior and conditioning for N = 5 samples with the fitted prior.
void BM_DynamicsFitWithPrior(benchmark::State& state) {
  const DynamicsPriorGmm prior = filled_prior(static_cast<int>(state.range(0)));
  const SampleBatch batch = plant_rollouts(kN, 999);
  LinearGaussianDynamics fit;
  for (auto _ : state) benchmark::DoNotOptimize(fit_dynamics(batch, &prior, DynamicsFitConfig{}, &fit));
}
BENCHMARK(BM_DynamicsFitWithPrior)->Arg(20)->Arg(100)->Unit(benchmark::kMillisecond);

// One KL-constrained trajectory optimisation (full dual search) on fitted dynamics and the
// placement cost expanded about the samples, from the initial controller.
void BM_TrajOptKl(benchmark::State& state) {
  const DynamicsPriorGmm prior = filled_prior(100);
  const SampleBatch batch = plant_rollouts(kN, 999);
  LinearGaussianDynamics dynamics;
  fit_dynamics(batch, &prior, DynamicsFitConfig{}, &dynamics);
  PlacementCostConfig cost_config;
  cost_config.targets = {Eigen::Vector3d(0.3, 0.1, 0.2), Eigen::Vector3d(0.3, 0.15, 0.2), Eigen::Vector3d(0.35, 0.1, 0.2)};
  cost_config.time_weights = time_weights(TimeWeightMode::kPaper, kT, 10.0);
  cost_config.action_weight = 1e-3;
  std::vector<CostDerivatives> derivs(kN);
  for (int n = 0; n < kN; ++n) placement_cost_derivatives(cost_config, batch.X[n], batch.U[n], &derivs[n]);
  QuadraticCost cost;
  expand_cost_about_samples(batch, derivs, &cost);
  InitControllerConfig init;
  init.x0 = dynamics.x0mu;
  LinearGaussianPolicy previous;
  init_lqr_controller(init, &previous);
  KlTrajOptResult result;
  for (auto _ : state) {
    benchmark::DoNotOptimize(optimize_trajectory_kl(dynamics, cost, previous, 1.0, 1.0, KlTrajOptConfig{}, &result));
  }
  state.counters["dual_iterations"] = result.iterations;
  state.counters["kl_over_eps"] = result.kl / result.kl_step;
}
BENCHMARK(BM_TrajOptKl)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gpsplace::gps

BENCHMARK_MAIN();
