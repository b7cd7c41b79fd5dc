#pragma once
// Adaptation of the KL step multiplier from predicted vs actual improvement (public GPS rule).
//
// All three costs are Laplace estimates (expected_trajectory_cost summed over t):
//   previous       — the previous controller under the previous dynamics fit,
//   new_predicted  — the new controller under the previous dynamics fit (what we expected),
//   new_actual     — the new controller under the dynamics fitted to its own samples.
// predicted = previous − new_predicted, actual = previous − new_actual. Modelling the
// improvement as I(ε) = a ε + b ε² through both points and maximising it over ε gives
//     change = predicted / (2 · max(1e-4, predicted − actual)),
// clipped to [min_change, max_change]; then step_mult ← clamp(change · step_mult,
// min_step_mult, max_step_mult). (The public code clips change to [0.1, 5]; the default here
// is [0.1, 10].)
namespace gpsplace::gps {

struct StepAdjustConfig {
  double min_change = 0.1;
  double max_change = 10.0;
  double min_step_mult = 0.01;
  double max_step_mult = 10.0;
};

struct StepAdjustResult {
  double predicted_improvement = 0.0;
  double actual_improvement = 0.0;
  double change = 1.0;           // the clipped multiplier applied
  double new_step_mult = 1.0;
};

StepAdjustResult adjust_step_mult(double step_mult, double previous_cost,
                                  double new_predicted_cost, double new_actual_cost,
                                  const StepAdjustConfig& config);

}  // namespace gpsplace::gps
