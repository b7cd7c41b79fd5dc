#pragma once
// KL-constrained trajectory optimisation (the GPS/MDGPS trajectory step): find η such that
// the max-entropy LQG controller of the augmented cost (lqg_backward.hpp) has
// KL(new ‖ previous) ≈ ε under the fitted dynamics, with
//     ε = base_kl_step · step_mult · T
// (one trust region for the whole trajectory, the public GPS convention with constraints not
// per step). The dual is searched in log η: KL > ε means η is too small (lo = η), KL < ε too
// large (hi = η). Until both ends of the bracket have been observed the search walks by
// factors of 10 towards the open side (clamped to [min_eta, max_eta], so a bound is evaluated
// exactly and reported); then it bisects geometrically, η = √(lo·hi). A backward pass that
// fails (Quu not PD) counts as "η too small". Stops when |KL − ε| ≤ kl_tolerance · ε.
#include <functional>

#include <Eigen/Core>

#include "linear_gaussian_dynamics.hpp"
#include "linear_gaussian_policy.hpp"
#include "lqg_backward.hpp"
#include "lqg_forward.hpp"
#include "quadratic_cost.hpp"
#include "status.hpp"

namespace gpsplace::gps {

struct KlTrajOptConfig {
  double base_kl_step = 0.2;  // nats per step at step_mult = 1
  double min_eta = 1e-8;
  double max_eta = 1e16;
  int max_iterations = 50;    // backward passes, failed ones included
  double kl_tolerance = 0.1;  // relative to ε
};

enum class DualOutcome {
  kConverged,        // |KL − ε| ≤ tolerance · ε
  kEtaAtMinimum,     // KL < ε even at min_eta: the constraint is inactive
  kEtaAtMaximum,     // KL > ε (or Quu not PD) at max_eta
  kMaxIterations,    // iteration budget spent or bracket collapsed; last feasible result kept
};

const char* dual_outcome_name(DualOutcome outcome);

struct KlTrajOptResult {
  LqgBackwardResult backward;         // controller, Quu, ... at the final η
  TrajectoryDistribution trajectory;  // its forward pass
  Eigen::VectorXd kl_per_step;        // T
  double kl = 0.0;                    // Σ_t kl_per_step
  double kl_step = 0.0;               // ε
  double eta = 0.0;
  int iterations = 0;
  int failed_backward_passes = 0;
  DualOutcome outcome = DualOutcome::kMaxIterations;
};

// Builds the cost the backward pass sees for a given η (> 0). The plain GPS step is
// kl_augmented_cost(cost, previous, η, out); a BADMM step adds its own terms here.
using EtaCostBuilder = std::function<Status(double eta, QuadraticCost* out)>;

// Searches η from `initial_eta` (clamped into [min_eta, max_eta]). The KL is always measured
// against `previous`. kOk with `out` holding the last successful backward pass (see outcome);
// kNotPositiveDefinite if no backward pass succeeded; kInvalidInput for bad arguments.
Status optimize_trajectory_kl(const LinearGaussianDynamics& dynamics,
                              const LinearGaussianPolicy& previous, const EtaCostBuilder& build_cost,
                              double step_mult, double initial_eta, const KlTrajOptConfig& config,
                              KlTrajOptResult* out);

// The plain GPS step: cost/η − log p̄.
Status optimize_trajectory_kl(const LinearGaussianDynamics& dynamics, const QuadraticCost& cost,
                              const LinearGaussianPolicy& previous, double step_mult,
                              double initial_eta, const KlTrajOptConfig& config,
                              KlTrajOptResult* out);

}  // namespace gpsplace::gps
