#include "traj_opt_kl.hpp"

#include <algorithm>
#include <cmath>

#include "trajectory_kl.hpp"

namespace gpsplace::gps {

const char* dual_outcome_name(DualOutcome outcome) {
  switch (outcome) {
    case DualOutcome::kConverged: return "converged";
    case DualOutcome::kEtaAtMinimum: return "eta at minimum";
    case DualOutcome::kEtaAtMaximum: return "eta at maximum";
    case DualOutcome::kMaxIterations: return "max iterations";
  }
  return "unknown";
}

Status optimize_trajectory_kl(const LinearGaussianDynamics& dynamics,
                              const LinearGaussianPolicy& previous, const EtaCostBuilder& build_cost,
                              double step_mult, double initial_eta, const KlTrajOptConfig& config,
                              KlTrajOptResult* out) {
  const int T = horizon(dynamics);
  if (out == nullptr || !build_cost || T < 1 || horizon(previous) != T ||
      !(config.min_eta > 0.0) || !(config.max_eta >= config.min_eta) ||
      !(config.base_kl_step > 0.0) || !(step_mult > 0.0) || config.max_iterations < 1 ||
      !std::isfinite(initial_eta)) {
    return Status::kInvalidInput;
  }
  const double kl_step = config.base_kl_step * step_mult * T;
  double lo = config.min_eta;
  double hi = config.max_eta;
  double eta = std::clamp(initial_eta, lo, hi);
  bool lo_seen = false;  // lo / hi set by an evaluated η (else they are the config bounds)
  bool hi_seen = false;
  // Relative slack for "η is at a bound".
  constexpr double kAtBound = 1e-12;
  constexpr double kCollapsed = 1e-10;

  bool have_result = false;
  KlTrajOptResult best;
  best.kl_step = kl_step;
  best.outcome = DualOutcome::kMaxIterations;
  int failures = 0;
  int it = 0;
  for (; it < config.max_iterations; ++it) {
    QuadraticCost cost;
    Status s = build_cost(eta, &cost);
    if (s != Status::kOk) return s;
    LqgBackwardResult backward;
    s = lqg_backward(dynamics, cost, &backward);
    if (s == Status::kInvalidInput) return s;
    bool kl_too_big = true;
    if (s == Status::kOk) {
      TrajectoryDistribution traj;
      Eigen::VectorXd kl_t;
      if ((s = lqg_forward(dynamics, backward.policy, &traj)) != Status::kOk) return s;
      if ((s = trajectory_kl(traj, backward.policy, previous, &kl_t)) != Status::kOk) return s;
      const double kl = kl_t.sum();
      have_result = true;
      best.backward = std::move(backward);
      best.trajectory = std::move(traj);
      best.kl_per_step = kl_t;
      best.kl = kl;
      best.eta = eta;
      if (std::abs(kl - kl_step) <= config.kl_tolerance * kl_step) {
        best.outcome = DualOutcome::kConverged;
        ++it;
        break;
      }
      kl_too_big = kl > kl_step;
    } else {
      ++failures;
    }
    // Update the bracket; a side not yet set by an evaluation is only a bound, so the search
    // walks towards it by decades (clamped to the bound) instead of bisecting.
    if (kl_too_big) {
      if (eta >= config.max_eta * (1.0 - kAtBound)) {
        best.outcome = DualOutcome::kEtaAtMaximum;
        ++it;
        break;
      }
      lo = eta;
      lo_seen = true;
      eta = hi_seen ? std::sqrt(lo * hi) : std::min(10.0 * lo, config.max_eta);
    } else {
      if (eta <= config.min_eta * (1.0 + kAtBound)) {
        best.outcome = DualOutcome::kEtaAtMinimum;
        ++it;
        break;
      }
      hi = eta;
      hi_seen = true;
      eta = lo_seen ? std::sqrt(lo * hi) : std::max(0.1 * hi, config.min_eta);
    }
    if (lo_seen && hi_seen && hi <= lo * (1.0 + kCollapsed)) {
      best.outcome = DualOutcome::kMaxIterations;
      ++it;
      break;
    }
  }
  if (!have_result) return Status::kNotPositiveDefinite;
  best.iterations = it;
  best.failed_backward_passes = failures;
  *out = std::move(best);
  return Status::kOk;
}

Status optimize_trajectory_kl(const LinearGaussianDynamics& dynamics, const QuadraticCost& cost,
                              const LinearGaussianPolicy& previous, double step_mult,
                              double initial_eta, const KlTrajOptConfig& config,
                              KlTrajOptResult* out) {
  const EtaCostBuilder builder = [&cost, &previous](double eta, QuadraticCost* augmented) {
    return kl_augmented_cost(cost, previous, eta, augmented);
  };
  return optimize_trajectory_kl(dynamics, previous, builder, step_mult, initial_eta, config, out);
}

}  // namespace gpsplace::gps
