// CNN policy step (cnn_step.hpp).
#include "gpsplace/cnn_step.hpp"

#include "gpsplace/limits.hpp"
#include "gpsplace/safety_clamp.hpp"

namespace gpsplace {

Status cnn_policy_step(const BlobView& blob, const CnnWorkspace& workspace, const CnnImage& image,
                       const float* state, const float* theta, const float* noise_chol,
                       Rng* noise, float* action, float* increment, float* setpoint,
                       CnnStatus* cnn_status) {
  if (cnn_status != nullptr) *cnn_status = CnnStatus::kOk;
  if (state == nullptr || theta == nullptr || action == nullptr || increment == nullptr ||
      setpoint == nullptr || (noise != nullptr && noise_chol == nullptr)) {
    return Status::kNullArgument;
  }
  if (!blob.has_cnn) return Status::kNoCnnPolicy;
  const CnnStatus cs = cnn_infer(blob.cnn, workspace, image, state, action);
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
