#include "step_adjust.hpp"

#include <algorithm>
#include <cmath>

namespace gpsplace::gps {

StepAdjustResult adjust_step_mult(double step_mult, double previous_cost,
                                  double new_predicted_cost, double new_actual_cost,
                                  const StepAdjustConfig& config) {
  StepAdjustResult r;
  r.predicted_improvement = previous_cost - new_predicted_cost;
  r.actual_improvement = previous_cost - new_actual_cost;
  double change = r.predicted_improvement /
                  (2.0 * std::max(1e-4, r.predicted_improvement - r.actual_improvement));
  if (!std::isfinite(change)) change = config.min_change;
  r.change = std::clamp(change, config.min_change, config.max_change);
  r.new_step_mult =
      std::clamp(r.change * step_mult, config.min_step_mult, config.max_step_mult);
  return r;
}

}  // namespace gpsplace::gps
