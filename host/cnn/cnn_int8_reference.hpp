#pragma once
// Host integer reference of the int8 CNN policy: plain loops in PyTorch's layouts (CHW
// activations, OIHW weights, unfolded biases), written independently of the runtime kernels
// (which use HWC, OHWI and zero-point-folded FC biases). The runtime's int8 output must equal
// it bit for bit. Requantisation follows the rule of cnn_fixed_point.hpp, restated here in
// 64-bit arithmetic: round(acc * M / 2^31) with ties toward +inf, then round(. / 2^-shift) with
// ties away from zero.
#include <cstdint>
#include <vector>

#include "cnn/cnn_int8_model.hpp"
#include "cnn/observation_normalisation.hpp"

namespace gpsplace::cnn {

// acc * multiplier * 2^(shift - 31) with the runtime's rounding.
int32_t reference_rescale(int32_t acc, int32_t multiplier, int32_t shift);

struct CnnInt8Activations {
  std::vector<int8_t> input;     // [C][H][W]
  std::vector<int8_t> conv1;     // [C1][H][W]
  std::vector<int8_t> pool1;     // [C1][H1][W1]
  std::vector<int8_t> conv2;     // [C2][H1][W1]
  std::vector<int8_t> features;  // [C2][Hf][Wf]
  // int8 values, or int16 ones in the 16-bit head (CnnInt8Model::head_bits):
  std::vector<int16_t> feature_points;  // [C2][2] (x, y), soft-argmax only; int16 when the concat
  std::vector<int16_t> concat;   // [Ncat]
  std::vector<int16_t> fc2;      // [F2]
  std::vector<float> action;     // [A], rad
};

// One sample: image H x W x C bytes (HWC), joint_info [J].
CnnInt8Activations cnn_int8_reference(const CnnInt8Model& model,
                                      const ObservationNormalisation& normalisation,
                                      const uint8_t* image, const float* joint_info);

}  // namespace gpsplace::cnn
