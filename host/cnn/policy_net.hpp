#pragma once
// The CNN policy network (paper section III, Table I) in libtorch, behind a plain C++ interface
// (host arrays in and out) so that callers never include libtorch:
//   u8 image HxWxC -> /255, normalise -> Conv1 3x3 same (C1) + ReLU -> max-pool 2x2
//   -> Conv2 3x3 same (C2) + ReLU -> [max-pool 2x2] -> flatten (channel-major)
//   -> [FC1 (F1) + ReLU] -> concat normalised joint info (J) -> FC2 (F2) + ReLU -> FC3 (A)
//   [+ S · concat with architecture.linear_skip; weights() then holds S, and the blob's form is
//   deployable_weights(weights()), linear_skip_fold.hpp].
//   With architecture.target_outputs > 0 the features also give the target's estimate
//   p̂ = T f + t and the relative joint inputs enter as (x_j − x*_j(p̂))/s_j; without
//   image_to_fc2 FC2 reads those inputs alone (the blob's form: target_estimate_fold.hpp).
// libtorch runs single-threaded (at::set_num_threads(1)) so results are reproducible.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "cnn/cnn_architecture.hpp"
#include "cnn/cnn_float_weights.hpp"
#include "cnn/observation_normalisation.hpp"

namespace gpsplace::cnn {

class CnnPolicyNet {
 public:
  // Weights initialised by libtorch's defaults after torch::manual_seed(seed); identity
  // normalisation until set_normalisation.
  CnnPolicyNet(const CnnArchitecture& architecture, uint64_t seed);
  ~CnnPolicyNet();
  CnnPolicyNet(CnnPolicyNet&&) noexcept;
  CnnPolicyNet& operator=(CnnPolicyNet&&) noexcept;

  const CnnArchitecture& architecture() const;

  void set_normalisation(const ObservationNormalisation& normalisation);
  const ObservationNormalisation& normalisation() const;

  // Replaces the joint part of the normalisation (mean, std: J values each, std > 0) without
  // changing the network's function: the joint values enter FC2 directly, so with
  // z = (j − m)/s and z' = (j − m')/s', FC2's joint columns become W·s'/s and its bias
  // b + W·(m' − m)/s. Lets training re-centre the joint inputs on the states it now visits
  // (the first iteration's velocities are mostly exploration noise: later ones are 10–30 of
  // those standard deviations). Returns false (nothing changed) on a size or std mismatch.
  bool rescale_joint_normalisation(const std::vector<float>& joint_mean, const std::vector<float>& joint_std);

  // Robot inputs FC2 does not read (unread[j] for j < J): training sees them as 0, and
  // weights() holds their FC2 (and skip) columns at zero, so the exported network computes the
  // same action from the raw input. Returns false (nothing changed) on a size mismatch.
  bool set_unread_robot_inputs(const std::vector<bool>& unread);

  CnnFloatWeights weights() const;
  // Sizes must match the architecture (returns false otherwise, weights unchanged).
  bool set_weights(const CnnFloatWeights& weights);

  // Mean actions (rad) for `count` samples: images count x H x W x C bytes (HWC),
  // joint_info count x J. Returns count x A values, row-major.
  std::vector<float> forward(const uint8_t* images, const float* joint_info, size_t count) const;

  struct Impl;  // libtorch state (torch_policy_module.hpp)
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gpsplace::cnn
