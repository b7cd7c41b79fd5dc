// CNN policy step (cnn_step.hpp).
#include "gpsplace/cnn_step.hpp"

#include "gpsplace/limits.hpp"
#include "gpsplace/safety_clamp.hpp"

namespace gpsplace {

float cnn_control_phase(uint32_t t, uint32_t horizon) {
  if (horizon < 2) return 0.0f;
  const uint32_t last = horizon - 1;
  return static_cast<float>(t < last ? t : last) / static_cast<float>(last);
}

namespace {

// The network's joint inputs with the phase appended (cnn_section.hpp): x[0 : J - 1] and the
// phase of step t, in the caller's buffer of J floats.
const float* joint_inputs_with_phase(const BlobView& blob, const float* state, uint32_t t, float* buffer) {
  const uint32_t from_state = cnn_state_input_count(blob.cnn);
  for (uint32_t k = 0; k < from_state; ++k) buffer[k] = state[k];
  buffer[from_state] = cnn_control_phase(t, blob.tvlg.horizon);
  return buffer;
}

}  // namespace

Status cnn_policy_step(const BlobView& blob, const CnnWorkspace& workspace, const CnnImage& image,
                       const float* state, uint32_t t, const float* theta, const float* noise_chol,
                       Rng* noise, float* action, float* increment, float* setpoint,
                       CnnStatus* cnn_status) {
  if (cnn_status != nullptr) *cnn_status = CnnStatus::kOk;
  if (state == nullptr || theta == nullptr || action == nullptr || increment == nullptr ||
      setpoint == nullptr || (noise != nullptr && noise_chol == nullptr)) {
    return Status::kNullArgument;
  }
  if (!blob.has_cnn) return Status::kNoCnnPolicy;
  float with_phase[kCnnMaxJointDim];
  const float* joint_inputs =
      blob.cnn.normalisation.phase_input ? joint_inputs_with_phase(blob, state, t, with_phase) : state;
  const CnnStatus cs = cnn_infer(blob.cnn, workspace, image, joint_inputs, action);
  if (cs != CnnStatus::kOk) {
    if (cnn_status != nullptr) *cnn_status = cs;
    return Status::kCnnInferenceFailed;
  }
  const uint32_t du = blob.cnn.dims.action_dim;  // == safety.joints (checked by the loader)
  if (noise != nullptr) {
    float eps[kMaxActionDim];
    for (uint32_t i = 0; i < du; ++i) eps[i] = rng_gaussian(noise);
    for (uint32_t i = 0; i < du; ++i) {
      const float* row = noise_chol + i * du;
      float acc = action[i];
      for (uint32_t l = 0; l <= i; ++l) {
        const float product = row[l] * eps[l];
        acc = acc + product;
      }
      action[i] = acc;
    }
  }
  return safety_clamp(blob.safety, action, theta, du, increment, setpoint);
}

}  // namespace gpsplace
