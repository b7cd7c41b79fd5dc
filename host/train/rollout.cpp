#include "train/rollout.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "gpsplace/arena.hpp"
#include "gpsplace/rng.hpp"
#include "gpsplace/state.hpp"
#include "gpsplace/tvlg.hpp"

namespace gpsplace::host {

void fill_sensor_frame(const sim::Observation& obs, SensorFrame* frame) {
  *frame = SensorFrame{};
  const int n = static_cast<int>(obs.q.size());
  for (int i = 0; i < n && i < static_cast<int>(kMaxJoints); ++i) {
    frame->q[i] = static_cast<float>(obs.q[i]);
    frame->qd[i] = static_cast<float>(obs.qd[i]);
  }
  for (int r = 0; r < 3; ++r) {
    frame->flange_position[r] = static_cast<float>(obs.flange_pos[r]);
    frame->flange_velocity[r] = static_cast<float>(obs.flange_lin_vel[r]);
    frame->flange_angular_velocity[r] = static_cast<float>(obs.flange_ang_vel[r]);
    for (int c = 0; c < 3; ++c) frame->flange_rotation[3 * r + c] = static_cast<float>(obs.flange_rot(r, c));
  }
}

uint64_t episode_seed(uint64_t run_seed, int iteration, int condition, int sample) {
  // splitmix64 finaliser over a packed key: distinct (iteration, condition, sample) triples
  // give unrelated seeds.
  uint64_t z = run_seed ^ (0x9E3779B97F4A7C15ull * (1u + static_cast<uint64_t>(iteration))) ^
               (static_cast<uint64_t>(condition) << 40) ^ (static_cast<uint64_t>(sample) << 20);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {

// The object points' mean distance from their targets and their mean offset (m), in one pass.
void mean_point_error(const sim::Observation& obs, const std::vector<Eigen::Vector3d>& targets, double* distance,
                      Eigen::Vector3d* offset) {
  *distance = 0.0;
  offset->setZero();
  if (targets.empty()) return;
  for (size_t i = 0; i < targets.size(); ++i) {
    const Eigen::Vector3d d = obs.points[i] - targets[i];
    *distance += d.norm();
    *offset += d;
  }
  *distance /= static_cast<double>(targets.size());
  *offset /= static_cast<double>(targets.size());
}

}  // namespace

Rollout run_episode(sim::Plant& plant, const BlobView& blob, const EpisodeStart& start, uint64_t seed,
                    const EpisodeController& controller) {
  if (start.has_target) {
    plant.reset_to_target(start.target, start.attitude_rad, seed);
  } else {
    plant.reset(start.condition, seed);
  }
  const int T = plant.horizon();
  const int dX = static_cast<int>(blob.layout.state_dim);
  const int n = plant.dofs();
  if (static_cast<int>(blob.safety.joints) != n) {
    throw std::runtime_error("the blob's safety section has " + std::to_string(blob.safety.joints) +
                             " joints, the arm has " + std::to_string(n));
  }

  Rollout r;
  r.X.setZero(T + 1, dX);
  r.U.setZero(T + 1, n);
  r.setpoints.setZero(T, n);
  r.distance_m.assign(T + 1, 0.0);
  r.offset_m.assign(T + 1, Eigen::Vector3d::Zero());
  const std::vector<Eigen::Vector3d> targets = plant.target_points();

  std::vector<float> x(dX), increment(n), setpoint(n);
  Eigen::VectorXd q_cmd(n);
  SensorFrame frame;
  for (int t = 0; t <= T; ++t) {
    const sim::Observation obs = plant.observe();
    fill_sensor_frame(obs, &frame);
    build_state(blob.layout, frame, x.data());
    for (int j = 0; j < dX; ++j) {
      r.X(t, j) = x[j];
      if (!std::isfinite(x[j])) r.finite = false;
    }
    mean_point_error(obs, targets, &r.distance_m[t], &r.offset_m[t]);
    if (t == T) break;
    controller(t, plant, frame, x.data(), increment.data(), setpoint.data());
    for (int j = 0; j < n; ++j) {
      r.U(t, j) = increment[j];
      r.setpoints(t, j) = setpoint[j];
      q_cmd[j] = setpoint[j];
      if (!std::isfinite(setpoint[j])) r.finite = false;
    }
    plant.step(q_cmd);
  }
  r.final_metrics = plant.metrics();
  return r;
}

Rollout run_tvlg_episode(sim::Plant& plant, const BlobView& blob, const EpisodeStart& start,
                         uint32_t controller_condition, bool noise, uint64_t seed) {
  const int T = plant.horizon();
  const int dU = static_cast<int>(blob.tvlg.action_dim);
  const int n = plant.dofs();
  if (static_cast<int>(blob.tvlg.horizon) < T || dU != n) {
    throw std::runtime_error("blob controller (T=" + std::to_string(blob.tvlg.horizon) +
                             ", dU=" + std::to_string(dU) + ") does not fit the plant (T=" +
                             std::to_string(T) + ", joints=" + std::to_string(n) + ")");
  }

  // The runtime's memory, as on the target: an arena sized from the blob.
  std::vector<uint8_t> arena_memory(runtime_arena_bytes(blob));
  Arena arena;
  arena_init(&arena, arena_memory.data(), arena_memory.size());
  TvlgWorkspace workspace;
  if (tvlg_workspace_init(blob, &arena, &workspace) != Status::kOk) {
    throw std::runtime_error("runtime arena too small for the blob");
  }
  Rng rng;
  rng_seed(&rng, seed);
  std::vector<float> theta(n);
  return run_episode(plant, blob, start, seed,
                     [&](int t, const sim::Plant&, const SensorFrame& frame, const float* x,
                         float* increment, float* setpoint) {
                       for (int j = 0; j < n; ++j) theta[j] = frame.q[j];
                       const Status s = tvlg_step(blob, &workspace, controller_condition,
                                                  static_cast<uint32_t>(t), x, theta.data(),
                                                  noise ? &rng : nullptr, increment, setpoint);
                       if (s != Status::kOk) {
                         throw std::runtime_error(std::string("runtime step failed: ") + status_name(s));
                       }
                     });
}

}  // namespace gpsplace::host
