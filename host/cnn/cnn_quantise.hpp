#pragma once
// Post-training quantisation of the CNN policy (scheme in cnn_int8_model.hpp), calibrated on a
// set of sampled observations: the float reference (cnn_float_reference.hpp) runs on each and
// the min/max of every quantised tensor sets its scale and zero point (the joint inputs' share of
// the concat range optionally from central quantiles, QuantisationOptions). Two adjustments, both
// so that the runtime needs only one requantisation form:
//   * an output scale is raised if needed so that every multiplier s_in s_w[c] / s_out < 1;
//   * FC1 writes straight into the concat (FC2 input) tensor, whose range covers both the FC1
//     outputs and the normalised joint info; without FC1, conv2's output tensor is the concat.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cnn/cnn_float_weights.hpp"
#include "cnn/cnn_int8_model.hpp"
#include "cnn/observation_normalisation.hpp"

namespace gpsplace::cnn {

struct QuantisationOptions {
  // The fraction of the calibration set's normalised joint values (all samples and components
  // pooled) that the concat tensor's range must hold: 1 = their min and max; c < 1 = the
  // (1 - c)/2 and (1 + c)/2 quantiles, so the rarest values saturate at the range's ends (the
  // runtime clamps, cnn_section.hpp) instead of coarsening every other input's step. Why: one
  // int8 scale serves the whole concat, and a few exploration outliers (15-18 standard
  // deviations of a wrist velocity) otherwise set it for the image features too.
  double joint_range_coverage = 1.0;
  // FC2's output at one scale per channel, from that channel's own calibration range, instead of
  // one for the tensor: the ratio to the tensor's scale is folded into FC3's weights, so the
  // blob's format and the runtime are unchanged (CnnInt8Model::fc2_channel_scale). Why: a few
  // FC2 units with large activations set the tensor's range, and the many small ones are then
  // resolved by a handful of steps.
  bool fc2_channel_scales = false;
  // 8: every activation int8 (kCnnFormatInt8). 16: the head's activations — the concat (FC2's
  // input) and FC2's output — int16 symmetric, scale = max|x| / 32767 over the calibration set
  // (kCnnFormatInt8Head16, cnn_section.hpp). Why: the concat's one scale spans the joint inputs'
  // exploration outliers and the image features alike; at 8 bits the features then get a few
  // dozen steps across their range. Needs FC1 or soft-argmax features, and is not combined with
  // fc2_channel_scales (an 8-bit remedy for the same coarseness).
  uint32_t head_bits = 8;
  // kCnnQuantTensorCount activation grids (CnnInt8Model::tensors) to use instead of calibrating
  // them, each where its scale keeps the layer's requantisation multipliers below 1 (else the
  // calibrated one): the weights are quantised anew on grids fixed earlier. Why: a network tuned
  // on given grids (quantisation_aware_tuning.hpp) is exported on those grids; recalibrated,
  // its ranges move by a step and the rounding it was tuned for moves with them. The pointer is
  // the caller's; nullptr = calibrate every tensor.
  const TensorQuantisation* activation_grids = nullptr;
};

// images: count x H x W x C bytes, joint_info: count x J. Returns false with a message when the
// model cannot be represented (count == 0, a bias or multiplier outside its integer range,
// a coverage outside (0, 1]).
bool quantise_cnn(const CnnFloatWeights& weights, const ObservationNormalisation& normalisation,
                  const uint8_t* images, const float* joint_info, size_t count,
                  CnnInt8Model* out, std::string* error, const QuantisationOptions& options = {});

// The range [lo, hi] holding the fraction `coverage` of `values` between its (1 - c)/2 and
// (1 + c)/2 quantiles (order statistics, no interpolation); min and max at c = 1. `values` is
// reordered. Empty input: the empty range (lo = +inf, hi = -inf).
void central_range(std::vector<float>& values, double coverage, float* lo, float* hi);

// Quantisation parameters of a real range [lo, hi] (widened to contain 0; scale at least
// min_scale): scale = (hi - lo) / 255, zero_point = round(-128 - lo / scale) in [-128, 127].
TensorQuantisation tensor_quantisation_from_range(float lo, float hi, float min_scale);

// Symmetric int16 parameters of a real range [lo, hi] (zero point 0): scale = max(|lo|, |hi|) /
// 32767, at least min_scale.
TensorQuantisation tensor_quantisation_symmetric16(float lo, float hi, float min_scale);

// m in (0, 1) as multiplier * 2^(shift - 31), multiplier in [2^30, 2^31). False if m is not
// in (2^-32, 1).
bool quantise_multiplier(double m, int32_t* multiplier, int32_t* shift);

}  // namespace gpsplace::cnn
