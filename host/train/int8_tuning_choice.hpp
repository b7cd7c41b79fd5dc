#pragma once
// Which of the quantisation-aware tuning's checked weights the int8 blob gets under
// cnn.int8_tuning.selection: training_runs (cnn_train_config.hpp): each checked set, quantised on
// the tuning's grids, has run noiselessly in int8 at the training conditions (and the selection
// targets); the most placements win, then the smaller rounded-action gap, then the earlier step.
// With cnn.selection_rank: vertices_first the placements at the training conditions count first.
// Why the gap breaks ties and not the distance: at equal placements the network nearer the float
// network's actions is expected to follow it at targets it was not run at, and the float network
// is the one chosen by its runs.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gpsplace::host {

struct Int8TuningCandidate {
  size_t step = 0;                // tuning step of the weights (0: untuned)
  double rms_gap_rad = 0.0;       // the rounded network's RMS action gap to the float network, rad
  int placed = 0;                 // noiseless int8 runs that placed the object
  int placed_at_conditions = 0;   // of them, the runs at the training conditions
  int runs = 0;                   // noiseless int8 runs
  double mean_distance_cm = 0.0;  // their mean final placement error, cm
  std::vector<uint8_t> blob;      // the int8 policy blob that ran (gpsplace train --keep-networks writes it)
};

// Index of the candidate to export; 0 for an empty list. `vertices_first`: cnn.selection_rank.
inline size_t best_int8_tuning_candidate(const std::vector<Int8TuningCandidate>& candidates,
                                         bool vertices_first = false) {
  size_t best = 0;
  for (size_t i = 1; i < candidates.size(); ++i) {
    const Int8TuningCandidate& c = candidates[i];
    const Int8TuningCandidate& b = candidates[best];
    if (vertices_first && c.placed_at_conditions != b.placed_at_conditions) {
      if (c.placed_at_conditions > b.placed_at_conditions) best = i;
      continue;
    }
    if (c.placed > b.placed || (c.placed == b.placed && c.rms_gap_rad < b.rms_gap_rad)) best = i;
  }
  return best;
}

}  // namespace gpsplace::host
