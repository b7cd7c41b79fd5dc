#pragma once
// The element-wise mean of several networks' raw weights: stochastic weight averaging along
// the training run (Izmailov et al., "Averaging weights leads to wider optima and better
// generalization", 2018). The BADMM trainer's policy steps fine-tune one network from the last
// (cnn_train_config.hpp, NetworkSelection::kWeightAverage), so the networks of its last policy
// steps share a basin and their mean is a network too; its function is not the mean of theirs.
#include <string>
#include <vector>

#include "cnn/cnn_float_weights.hpp"

namespace gpsplace::cnn {

// `out` = the mean of `networks` in every learnt and constant array (a constant the networks
// share stays itself, up to rounding). Returns false with `error` naming the array when the
// list is empty or the networks' architectures or array sizes differ; `out` is then untouched.
bool average_cnn_weights(const std::vector<CnnFloatWeights>& networks, CnnFloatWeights* out, std::string* error);

}  // namespace gpsplace::cnn
