#pragma once
// The int8 policy's cost against the float policy it was quantised from, measured on
// observations the policy acts on: the trainer reports it on its last policy step's states
// (summary.json "int8_action_error"), so a run's int8 results can be read against how far its
// quantised network moves the action. Both sides are the host references
// (cnn_float_reference.hpp, cnn_int8_reference.hpp), which the runtime matches.
#include <cstddef>
#include <cstdint>

#include "cnn/cnn_float_weights.hpp"
#include "cnn/cnn_int8_model.hpp"
#include "cnn/observation_normalisation.hpp"

namespace gpsplace::cnn {

struct Int8ActionError {
  size_t samples = 0;
  double rms_rad = 0.0;        // RMS over samples and components of action_int8 - action_float
  double max_abs_rad = 0.0;    // largest |action_int8 - action_float| component
  double float_rms_rad = 0.0;  // RMS of action_float: the scale the error is read against
  // Soft-argmax networks (0 otherwise): RMS of the dequantised int8 feature points minus the
  // float ones, in the feature points' normalised image coordinates ([-1, 1] across the map).
  double feature_point_rms = 0.0;
  // Where the error arises, each the dequantised int8 tensor minus the float one, RMS over
  // samples and entries: FC2's input (the concat of image features and normalised joints) and
  // FC2's output (after ReLU), with the float FC2 output's RMS to read the latter against.
  double concat_rms = 0.0;
  double fc2_rms = 0.0;
  double fc2_float_rms = 0.0;
};

// `weights` is the deployable float network `model` was quantised from (a target estimate
// folded, target_estimate_fold.hpp); images count x H x W x C bytes (HWC), joint_info
// count x J. Sizes are the caller's contract, as for quantise_cnn.
Int8ActionError int8_action_error(const CnnFloatWeights& weights, const CnnInt8Model& model,
                                  const ObservationNormalisation& normalisation, const uint8_t* images,
                                  const float* joint_info, size_t count);

}  // namespace gpsplace::cnn
