#pragma once
// Host float reference of the CNN policy: naive loops in PyTorch's layouts (CHW activations,
// OIHW weights), independent of the runtime kernels. Used for int8 calibration (it exposes every
// intermediate tensor) and as a cross-check of the libtorch forward pass.
#include <cstdint>
#include <vector>

#include "cnn/cnn_float_weights.hpp"
#include "cnn/observation_normalisation.hpp"

namespace gpsplace::cnn {

struct CnnFloatActivations {
  std::vector<float> input;     // [C][H][W] normalised image
  std::vector<float> conv1;     // [C1][H][W] after ReLU
  std::vector<float> pool1;     // [C1][H1][W1]
  std::vector<float> conv2;     // [C2][H1][W1] after ReLU
  std::vector<float> features;  // [C2][Hf][Wf] flattened channel-major (after pool2 if any)
  std::vector<float> feature_points;  // [C2][2] (x, y), soft-argmax only
  std::vector<float> fc1;       // [F1] after ReLU (empty without FC1)
  std::vector<float> joints;    // [J] normalised
  std::vector<float> fc2;       // [F2] after ReLU
  std::vector<float> action;    // [A], with the linear skip's S c if the network has one
};

// One sample: image H x W x C bytes (HWC), joint_info [J]. A network with a target estimate
// (architecture.target_outputs > 0) must be folded first (target_estimate_fold.hpp).
CnnFloatActivations cnn_float_reference(const CnnFloatWeights& weights,
                                        const ObservationNormalisation& normalisation,
                                        const uint8_t* image, const float* joint_info);

}  // namespace gpsplace::cnn
