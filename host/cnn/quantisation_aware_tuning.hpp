#pragma once
// Quantisation-aware fine-tuning of a deployable CNN policy before its int8 export: the network
// is run with every tensor the int8 model quantises rounded to its grid (the calibrated model's
// activation scales and zero points, per-output-channel weight scales max|w_c| / 127 of the
// weights being tuned), gradients passed straight through the rounding where the value lies
// inside the grid's range and stopped where it saturates, and Adam moves the float weights so
// that this rounded network's action matches the untuned float network's on the training
// observations (distillation, mean squared action gap in rad²). The tuned weights are then
// quantised as any network is (cnn_quantise.hpp); the float blob keeps the untuned network.
//
// Why: post-training quantisation rounds each weight to its nearest grid point independently;
// in the soft-argmax policy those errors add up at the descent step to a centimetre at the peg
// (tests/badmm/experiments/README.md). Tuning lets the weights compensate for each other's
// rounding, which rounding alone cannot.
//
// Host only (libtorch); the runtime and the blob format are unchanged.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cnn/cnn_float_weights.hpp"
#include "cnn/cnn_int8_model.hpp"
#include "cnn/observation_normalisation.hpp"

namespace gpsplace::cnn {

struct QuantisationAwareTuningConfig {
  size_t steps = 0;              // Adam steps; 0 = no tuning
  double learning_rate = 1e-5;   // Adam's step size at the first step, half-cosine to 0
  size_t batch_size = 64;        // observations per step (capped at the set's size)
  size_t check_every = 50;       // steps between evaluations of the gap over the whole set
  uint64_t seed = 1;             // minibatch order
};

struct QuantisationAwareTuningReport {
  // Mean over the set of |u_rounded - u_float|² / A (rad²) in the rounded network with the
  // calibrated activation grids: before the first step, and of the weights returned.
  double initial_mean_squared_gap = 0.0;
  double final_mean_squared_gap = 0.0;
  size_t steps = 0;      // Adam steps taken
  size_t best_step = 0;  // the step whose weights are returned (0: the untuned ones)
};

// One set of weights the tuning checked: the untuned ones (step 0) and every check_every-th
// step's (and the last's), with the gap over the whole set (rad², as the report's).
struct TuningCheckpoint {
  size_t step = 0;
  double mean_squared_gap = 0.0;
  CnnFloatWeights weights;
};

enum class TuningStatus { kOk, kEmptySet, kUnsupported, kNonFiniteLoss };
const char* tuning_status_name(TuningStatus status);

// `deployable`: a plain network (no linear skip, no target estimate: deployable_weights);
// `calibrated`: its post-training quantisation (the activation grids); images count x H x W x C
// bytes (HWC), joint_info count x J. On kOk *tuned holds the tuned weights (same architecture);
// otherwise *tuned is untouched and *error says why (kUnsupported: per-channel FC2 output scales,
// or a model of another architecture; kNonFiniteLoss: the loss diverged). Where `checkpoints` is
// not null it receives every checked set of weights, the untuned first, in step order, for a
// caller that chooses among them by another measure (the closed loop's placements).
TuningStatus tune_for_quantisation(const CnnFloatWeights& deployable, const CnnInt8Model& calibrated,
                                   const ObservationNormalisation& normalisation, const uint8_t* images,
                                   const float* joint_info, size_t count, const QuantisationAwareTuningConfig& config,
                                   CnnFloatWeights* tuned, QuantisationAwareTuningReport* report, std::string* error,
                                   std::vector<TuningCheckpoint>* checkpoints = nullptr);

// The rounded network's actions, count x A (rad): `weights` on `model`'s activation grids with
// their own per-channel weight grids — what tuning minimises, and what the integer reference of
// quantise_cnn(weights) on those grids computes up to rounding ties and the bias's int32 step.
std::vector<float> rounded_network_actions(const CnnFloatWeights& weights, const CnnInt8Model& model,
                                           const ObservationNormalisation& normalisation, const uint8_t* images,
                                           const float* joint_info, size_t count);

}  // namespace gpsplace::cnn
