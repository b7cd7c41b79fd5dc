#pragma once
// Episodes driven by the blob's CNN policy through the runtime, exactly as deployed: per control
// step the plant's camera image (sim::Plant::render) and the runtime's state x_t (of which the
// CNN reads [q; qd] or all) go through cnn_policy_step (cnn_step.hpp: cnn_infer, optional exploration noise, the safety
// clamp), and the runtime's state x_t (build_state) is recorded for the dynamics fit. Same
// indexing as rollout.hpp: T + 1 states, T increments.
//
// For CNN training the episodes (CNN or TVLG) can also record their observations: the image and
// what the blob's CNN reads of x_t (its first joint_dim entries) at every step t < T.
#include <cstdint>
#include <string>
#include <vector>

#include "gpsplace/blob_view.hpp"
#include "gpsplace/cnn.hpp"
#include "sim/plant.hpp"
#include "train/rollout.hpp"

namespace gpsplace::host {

// The CNN runtime's memory for one blob (an arena of cnn_arena_bytes, prepared by cnn_prepare),
// as the target holds it. The blob bytes must outlive it. Not shared between threads.
class CnnPolicyRuntime {
 public:
  // Throws std::runtime_error if the blob has no CNN sections or cnn_prepare refuses.
  explicit CnnPolicyRuntime(const BlobView& blob);
  const CnnWorkspace& workspace() const { return workspace_; }

 private:
  std::vector<uint8_t> arena_;
  CnnWorkspace workspace_{};
};

// Per step t < T of one episode: the camera image (HWC bytes) and the joint info (J floats).
struct ObservationLog {
  int height = 0, width = 0, channels = 3;
  int joint_dim = 0;
  bool phase_input = false;       // the last of the J values is the step's phase (cnn_section.hpp)
  std::vector<uint8_t> images;    // T x H x W x C
  std::vector<float> joint_info;  // T x J: x_t[0 : J], [q (rad); qd (rad/s)] first, as the runtime reads it
                                  // (with the CNN's phase input: x_t[0 : J - 1] and t / (T - 1))
};

// The blob's CNN expects camera images of exactly its input size; throws std::runtime_error
// naming both sizes (and plant.camera.width/height) when the plant's camera differs.
void check_camera_matches_cnn(const BlobView& blob, const sim::Plant& plant);

// One episode of the CNN policy. `noise_chol` (dU x dU lower, row-major; the policy covariance's
// Cholesky factor) empty = noiseless; otherwise the runtime RNG seeded with `seed` draws the
// noise. `log` (nullable) receives the observations.
Rollout run_cnn_episode(sim::Plant& plant, const BlobView& blob, const CnnPolicyRuntime& runtime,
                        const EpisodeStart& start, const std::vector<float>& noise_chol, uint64_t seed,
                        ObservationLog* log);

// run_tvlg_episode that also renders and records the observations (for CNN training).
Rollout run_tvlg_episode_observed(sim::Plant& plant, const BlobView& blob, const EpisodeStart& start,
                                  uint32_t controller_condition, bool noise, uint64_t seed,
                                  ObservationLog* log);

}  // namespace gpsplace::host
