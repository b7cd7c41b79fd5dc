#pragma once
// One episode of the plant driven by a controller from a parameter blob, through the runtime
// exactly as deployed: sensor frame (float) → build_state → tvlg_step → setpoint → plant.
//
// Indexing. The plant runs T control steps (PlantConfig::horizon). The episode records the
// T + 1 states x_0 … x_T the runtime built (x_T is the state after the last setpoint, where the
// placement is judged) and the T increments u_0 … u_{T−1} it applied (setpoint − θ_t, after
// clamping). The GPS problem built from it has T + 1 steps: step T has no action to take (its
// recorded action is 0 and the exported controller has only T steps), but it carries the cost
// of the final state, so the last real action is optimised for where it leaves the object.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "gpsplace/blob_view.hpp"
#include "gpsplace/state.hpp"
#include "sim/plant.hpp"

namespace gpsplace::host {

struct Rollout {
  Eigen::MatrixXd X;          // (T+1)×dX, row t = x_t as the runtime built it (float → double)
  Eigen::MatrixXd U;          // (T+1)×dU, row t = applied increment (rad); row T = 0
  Eigen::MatrixXd setpoints;  // T×n commanded joint positions (rad), exactly as sent (float)
  std::vector<double> distance_m;  // T+1: mean distance of the object points to their targets
  // T+1: mean of the object points' offsets from their targets (point − target, base frame, m),
  // from the points the state is built from (where a run goes, not only where it ends)
  std::vector<Eigen::Vector3d> offset_m;
  sim::Metrics final_metrics;      // after the last step
  bool finite = true;              // false if any state, action or setpoint was NaN/Inf
};

// How to start the episode: a condition of the plant's config, or any target (CNN tests).
struct EpisodeStart {
  int condition = 0;           // plant condition for reset(); ignored when has_target
  bool has_target = false;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double attitude_rad = 0.0;
};

// One control step of some policy: from the time t, the plant (for the camera), the sensor
// frame and the state x_t the runtime built, writes the n-joint increment and setpoint (rad).
// Throws std::runtime_error when the runtime refuses the step.
using EpisodeController = std::function<void(int t, const sim::Plant& plant, const SensorFrame& frame,
                                             const float* x, float* increment, float* setpoint)>;

// Resets the plant (condition or target, seeded with `seed`) and runs T steps of `controller`,
// recording the states, increments and setpoints as above.
Rollout run_episode(sim::Plant& plant, const BlobView& blob, const EpisodeStart& start, uint64_t seed,
                    const EpisodeController& controller);

// Runs one episode with the blob's TVLG controller `controller_condition`. With `noise` the
// runtime draws exploration noise from its RNG seeded with `seed` (which also seeds the
// plant). Throws std::runtime_error if the runtime rejects a step (it cannot after a valid
// load; that would be a bug).
Rollout run_tvlg_episode(sim::Plant& plant, const BlobView& blob, const EpisodeStart& start,
                         uint32_t controller_condition, bool noise, uint64_t seed);

// The runtime's sensor frame from a plant observation (double → float).
void fill_sensor_frame(const sim::Observation& obs, SensorFrame* frame);

// A seed for episode `sample` of condition `condition` at iteration `iteration`, mixed from
// the run's seed so that every episode has its own stream whatever order they run in.
uint64_t episode_seed(uint64_t run_seed, int iteration, int condition, int sample);

}  // namespace gpsplace::host
