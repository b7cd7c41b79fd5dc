#pragma once
// Guided policy search for time-varying linear-Gaussian controllers (paper section II), one
// controller per condition. Each iteration, per condition:
//   1. export every condition's controller into one blob and sample N noisy episodes of it
//      through the runtime (rollout.hpp), plus one noiseless episode for the learning curve;
//   2. add the samples to the condition's GMM prior and fit the dynamics (eq. 2);
//   3. quadratise the paper's cost (eqs. 7–9) about the samples;
//   4. adapt the KL step from predicted vs actual improvement of the last step;
//   5. solve the KL-constrained LQG problem (eqs. 3–5) for the next controller.
// Conditions are independent and run on `threads` workers; every episode has its own seed, so
// the result does not depend on the thread count or scheduling.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gps/cost_placement.hpp"
#include "gps/dynamics_prior_gmm.hpp"
#include "gps/linear_gaussian_dynamics.hpp"
#include "gps/linear_gaussian_policy.hpp"
#include "gps/quadratic_cost.hpp"
#include "gps/sample_batch.hpp"
#include "sim/plant.hpp"
#include "train/controller_export.hpp"
#include "train/train_config.hpp"

namespace gpsplace::host {

struct ConditionIterationStats {
  double mean_cost = 0.0;               // Σ_t l_t of the noisy samples, averaged
  double mean_final_distance_cm = 0.0;  // noisy samples, after the last step
  double noiseless_final_distance_cm = 0.0;
  bool noiseless_constraint_ok = false;
  bool noiseless_success = false;
  double kl = 0.0, kl_step = 0.0, eta = 0.0, step_mult = 0.0;
  std::string dual_outcome;
};

struct IterationStats {
  int iteration = 0;
  int samples_so_far = 0;   // noisy training samples per condition, this iteration included
  double mean_cost = 0.0;   // over conditions
  double seconds_sampling = 0.0, seconds_dynamics = 0.0, seconds_traj_opt = 0.0;
  std::vector<ConditionIterationStats> conditions;
};

// What one condition's iteration saw and produced (for --dump).
struct ConditionIterationData {
  gps::SampleBatch samples;
  gps::LinearGaussianDynamics dynamics;
  std::vector<gps::NiwPrior> prior_per_step;  // T−1 entries (empty without a prior)
  gps::QuadraticCost cost;                    // task cost alone
  gps::LinearGaussianPolicy previous, next;
  double eta = 0.0, kl_step = 0.0, kl = 0.0;
};

struct TrainCallbacks {
  // After every iteration, with the blob of the new controllers.
  std::function<void(const IterationStats&, const std::vector<uint8_t>& blob)> on_iteration;
  // Per condition, when dumps are wanted (called from worker threads, one condition each).
  std::function<void(int iteration, int condition, const ConditionIterationData&)> on_dump;
  // Polled between iterations; true stops training after the current one (SIGINT).
  std::function<bool()> should_stop;
};

struct TrainResult {
  std::vector<gps::LinearGaussianPolicy> policies;  // T+1 steps each (see rollout.hpp)
  std::vector<uint8_t> blob;                        // the last good controllers
  std::vector<IterationStats> history;
  // Noise-free episode of each condition's final controllers (the blob above), after training.
  std::vector<double> final_distance_cm;
  std::vector<bool> final_success;
  bool stopped_early = false;
  std::string error;  // non-empty if an iteration was aborted (non-finite samples, solver)
};

// Deployment facts of the plant (limits, object points, targets) for the blob.
DeploymentInfo deployment_info(const TrainConfig& config);

// Pieces of one condition's GPS iteration, shared with the BADMM trainer (badmm_trainer.hpp).
// The paper's placement cost (eqs. 7–9) of condition `condition` over the T + 1 GPS steps.
gps::PlacementCostConfig condition_cost_config(const TrainConfig& config, const DeploymentInfo& info,
                                               int condition, int T);
// The initial LQR controller (T + 1 steps) about the start state as the runtime builds it.
// Resets `plant` to the condition. Throws ConfigError if the init settings give no controller.
gps::LinearGaussianPolicy initial_condition_controller(const TrainConfig& config, const DeploymentInfo& info,
                                                       sim::Plant& plant, int condition);
// Eq. 2: updates the GMM prior with the batch (when enabled) and fits the dynamics. Returns ""
// or what failed.
std::string fit_condition_dynamics(const TrainConfig& config, const gps::SampleBatch& batch,
                                   uint64_t prior_seed, gps::DynamicsPriorGmm* prior,
                                   gps::LinearGaussianDynamics* dynamics);
// The task cost quadratised about the samples; *mean_cost (nullable) = mean Σ_t l_t.
std::string quadratise_condition_cost(const gps::PlacementCostConfig& cost_config,
                                      const gps::SampleBatch& batch, gps::QuadraticCost* cost,
                                      double* mean_cost);
// Σ_t E[c_t] of a controller under fitted dynamics (NaN if the forward pass fails).
double expected_total_cost(const gps::LinearGaussianDynamics& dyn, const gps::LinearGaussianPolicy& pol,
                           const gps::QuadraticCost& cost);

// Runs the whole training. Throws ConfigError/sim errors for a bad config; an iteration that
// fails (non-finite samples, no PD solution) stops training with `error` set and the last good
// controllers kept.
TrainResult train_lg(const TrainConfig& config, const TrainCallbacks& callbacks);

}  // namespace gpsplace::host
