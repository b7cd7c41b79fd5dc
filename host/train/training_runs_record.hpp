#pragma once
// A network's noiseless runs as cnn.network_selection judges it (cnn_train_config.hpp): the
// record of one candidate network and the rank between two records. The runs are deterministic
// (no noise), so a record is a fact about the network, not a sample.
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace gpsplace::host {

// A network's noiseless episodes, one per training condition or selection target.
struct NoiselessRuns {
  std::vector<double> distance_cm;  // final placement error per episode
  std::vector<bool> placed;         // the task's constraint met, per episode
  int successes = 0;
};

// One network's noiseless runs that cnn.network_selection judges it by: the float network's at
// the training conditions, its int8 form's there with best_float_and_int8_runs, and both at the
// cnn.selection_targets (empty where not run).
struct TrainingRunsRecord {
  NoiselessRuns float_vertices, int8_vertices, float_targets, int8_targets;
  int runs = 0;                        // every run of the record, vertices and targets
  int successes = 0;                   // over every run of the record
  int vertex_successes = 0;            // over the float and int8 runs at the training conditions
  double mean_distance_cm = INFINITY;  // over every run of the record
};

// Mean of `v`; NaN for an empty list.
inline double mean_of(const std::vector<double>& v) {
  double sum = 0.0;
  for (double d : v) sum += d;
  return v.empty() ? NAN : sum / static_cast<double>(v.size());
}

// More objects placed, then nearer on average; with `vertices_first` (cnn.selection_rank) more
// placed at the training conditions before more placed over all. A non-finite mean is never
// better.
inline bool better_training_runs(const TrainingRunsRecord& a, const TrainingRunsRecord& b, bool vertices_first) {
  if (vertices_first && a.vertex_successes != b.vertex_successes) return a.vertex_successes > b.vertex_successes;
  if (a.successes != b.successes) return a.successes > b.successes;
  return a.mean_distance_cm < b.mean_distance_cm;
}

inline TrainingRunsRecord training_runs_record(NoiselessRuns float_vertices, NoiselessRuns int8_vertices,
                                        NoiselessRuns float_targets, NoiselessRuns int8_targets) {
  TrainingRunsRecord r;
  r.float_vertices = std::move(float_vertices);
  r.int8_vertices = std::move(int8_vertices);
  r.float_targets = std::move(float_targets);
  r.int8_targets = std::move(int8_targets);
  double sum = 0.0;
  for (const NoiselessRuns* g : {&r.float_vertices, &r.int8_vertices, &r.float_targets, &r.int8_targets}) {
    r.successes += g->successes;
    if (g == &r.float_vertices || g == &r.int8_vertices) r.vertex_successes += g->successes;
    for (double d : g->distance_cm) sum += d;
    r.runs += static_cast<int>(g->distance_cm.size());
  }
  r.mean_distance_cm = r.float_vertices.distance_cm.empty() || !std::isfinite(sum) ? INFINITY : sum / r.runs;
  return r;
}

}  // namespace gpsplace::host
