#pragma once
// `gpsplace train --dump DIR`: per iteration i and condition m, DIR/itr_<iii>/cond_<m>/*.npy
// (float64, C order) with the samples, the fitted dynamics and prior, the task cost's
// quadratic expansion, and the previous and new controllers. Shapes (D = dX + dU + dX, T the
// GPS horizon = plant horizon + 1, see rollout.hpp) are listed in the README.
#include <string>

#include "train/lg_trainer.hpp"

namespace gpsplace::host {

// Writes one condition's dump; throws std::runtime_error naming the file on a write error.
void write_iteration_dump(const std::string& dir, int iteration, int condition,
                          const ConditionIterationData& data);

}  // namespace gpsplace::host
