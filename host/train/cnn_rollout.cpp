#include "train/cnn_rollout.hpp"

#include <stdexcept>
#include <string>

#include "gpsplace/arena.hpp"
#include "gpsplace/cnn_step.hpp"
#include "gpsplace/rng.hpp"
#include "gpsplace/tvlg.hpp"
#include "sim/image.hpp"

namespace gpsplace::host {

CnnPolicyRuntime::CnnPolicyRuntime(const BlobView& blob) {
  if (!blob.has_cnn) throw std::runtime_error("the blob has no CNN policy section");
  arena_.resize(cnn_arena_bytes(blob.cnn));
  const CnnStatus s = cnn_prepare(blob.cnn, arena_.data(), arena_.size(), &workspace_);
  if (s != CnnStatus::kOk) throw std::runtime_error(std::string("cnn_prepare: ") + cnn_status_name(s));
}

void check_camera_matches_cnn(const BlobView& blob, const sim::Plant& plant) {
  if (!blob.has_cnn) throw std::runtime_error("the blob has no CNN policy section");
  const CnnDims& d = blob.cnn.dims;
  const sim::CameraConfig& cam = plant.plant_config().camera;
  if (static_cast<int>(d.image_width) != cam.width || static_cast<int>(d.image_height) != cam.height ||
      d.image_channels != 3) {
    throw std::runtime_error("the blob's CNN expects " + std::to_string(d.image_width) + "x" +
                             std::to_string(d.image_height) + "x" + std::to_string(d.image_channels) +
                             " images but the camera renders " + std::to_string(cam.width) + "x" +
                             std::to_string(cam.height) +
                             "x3 (plant.camera.width/height of the config must match the network)");
  }
  const uint32_t from_state = cnn_state_input_count(blob.cnn);
  if (static_cast<int>(from_state) != 2 * plant.dofs() && from_state != blob.layout.state_dim) {
    throw std::runtime_error("the blob's CNN reads " + std::to_string(from_state) +
                             " state values, the arm has " + std::to_string(plant.dofs()) +
                             " joints (2n values) and a state of " + std::to_string(blob.layout.state_dim));
  }
}

namespace {

// The log keeps what the blob's CNN reads: the first joint_dim entries of x ([q; qd] without a
// CNN), or with the phase input (cnn_section.hpp) the first joint_dim - 1 and the phase.
void start_log(ObservationLog* log, const sim::Plant& plant, const BlobView& blob) {
  if (log == nullptr) return;
  const sim::CameraConfig& cam = plant.plant_config().camera;
  log->height = cam.height;
  log->width = cam.width;
  log->channels = 3;
  log->joint_dim = blob.has_cnn ? static_cast<int>(blob.cnn.dims.joint_dim) : 2 * plant.dofs();
  log->phase_input = blob.has_cnn && blob.cnn.normalisation.phase_input != 0;
  log->images.clear();
  log->joint_info.clear();
  log->images.reserve(static_cast<size_t>(plant.horizon()) * cam.width * cam.height * 3);
  log->joint_info.reserve(static_cast<size_t>(plant.horizon()) * log->joint_dim);
}

// `state`: x_t as the runtime built it; x begins with [q; qd]. `phase`: t / (T - 1), logged as
// the last value when the blob's CNN reads it.
void append_observation(ObservationLog* log, const sim::Image& image, const float* state, float phase) {
  log->images.insert(log->images.end(), image.rgb.begin(), image.rgb.end());
  const int from_state = log->joint_dim - (log->phase_input ? 1 : 0);
  log->joint_info.insert(log->joint_info.end(), state, state + from_state);
  if (log->phase_input) log->joint_info.push_back(phase);
}

}  // namespace

Rollout run_cnn_episode(sim::Plant& plant, const BlobView& blob, const CnnPolicyRuntime& runtime,
                        const EpisodeStart& start, const std::vector<float>& noise_chol, uint64_t seed,
                        ObservationLog* log) {
  check_camera_matches_cnn(blob, plant);
  const int n = plant.dofs();
  const bool noise = !noise_chol.empty();
  if (noise && noise_chol.size() != static_cast<size_t>(n) * n) {
    throw std::invalid_argument("CNN noise: the Cholesky factor must be " + std::to_string(n) + "x" +
                                std::to_string(n));
  }
  Rng rng;
  rng_seed(&rng, seed);
  start_log(log, plant, blob);
  sim::Image image;
  std::vector<float> theta(n), action(n);
  return run_episode(plant, blob, start, seed,
                     [&](int t, const sim::Plant& p, const SensorFrame& frame, const float* x, float* increment,
                         float* setpoint) {
                       p.render(image);
                       for (int j = 0; j < n; ++j) theta[j] = frame.q[j];
                       const CnnImage cnn_image{image.rgb.data(), static_cast<uint32_t>(image.height),
                                                static_cast<uint32_t>(image.width), 3};
                       CnnStatus cs = CnnStatus::kOk;
                       const Status s = cnn_policy_step(blob, runtime.workspace(), cnn_image, x,
                                                        static_cast<uint32_t>(t), theta.data(), noise ? noise_chol.data() : nullptr,
                                                        noise ? &rng : nullptr, action.data(), increment,
                                                        setpoint, &cs);
                       if (s != Status::kOk) {
                         throw std::runtime_error(std::string("CNN step failed: ") + status_name(s) + " (" +
                                                  cnn_status_name(cs) + ")");
                       }
                       if (log != nullptr) {
                         append_observation(log, image, x, cnn_control_phase(static_cast<uint32_t>(t), blob.tvlg.horizon));
                       }
                     });
}

Rollout run_tvlg_episode_observed(sim::Plant& plant, const BlobView& blob, const EpisodeStart& start,
                                  uint32_t controller_condition, bool noise, uint64_t seed,
                                  ObservationLog* log) {
  if (log == nullptr) return run_tvlg_episode(plant, blob, start, controller_condition, noise, seed);
  const int n = plant.dofs();
  std::vector<uint8_t> arena_memory(runtime_arena_bytes(blob));
  Arena arena;
  arena_init(&arena, arena_memory.data(), arena_memory.size());
  TvlgWorkspace workspace;
  if (tvlg_workspace_init(blob, &arena, &workspace) != Status::kOk) {
    throw std::runtime_error("runtime arena too small for the blob");
  }
  if (static_cast<int>(blob.tvlg.horizon) < plant.horizon() || static_cast<int>(blob.tvlg.action_dim) != n) {
    throw std::runtime_error("the blob's controllers do not fit the plant");
  }
  Rng rng;
  rng_seed(&rng, seed);
  start_log(log, plant, blob);
  sim::Image image;
  std::vector<float> theta(n);
  return run_episode(plant, blob, start, seed,
                     [&](int t, const sim::Plant& p, const SensorFrame& frame, const float* x, float* increment,
                         float* setpoint) {
                       p.render(image);
                       for (int j = 0; j < n; ++j) theta[j] = frame.q[j];
                       const Status s = tvlg_step(blob, &workspace, controller_condition, static_cast<uint32_t>(t),
                                                  x, theta.data(), noise ? &rng : nullptr, increment, setpoint);
                       if (s != Status::kOk) {
                         throw std::runtime_error(std::string("runtime step failed: ") + status_name(s));
                       }
                       append_observation(log, image, x, cnn_control_phase(static_cast<uint32_t>(t), blob.tvlg.horizon));
                     });
}

}  // namespace gpsplace::host
