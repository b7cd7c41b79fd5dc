#pragma once
// The deployable form of a CNN policy trained with cnn.linear_skip (cnn_architecture.hpp):
// u = FC3(ReLU(FC2 c)) + S c, c = [image features; normalised joints], S [A][Ncat].
//
// The blob and the runtime know only Table I's layers, and need not learn more: since
// z = ReLU(z) − ReLU(−z), the skip is 2A more FC2 units with rows S and −S (bias 0) read by
// FC3 with weights +1 and −1 into their action component:
//   FC2' = [W2; S; −S], b2' = [b2; 0; 0],  FC3' = [W3, I, −I].
// The folded network computes the same function (in exact arithmetic; in float32 the extra
// units' sums differ from S c by rounding only) and is a plain network of fc2_outputs + 2A.
#include "cnn/cnn_float_weights.hpp"

namespace gpsplace::cnn {

// Weights of a network without linear_skip are returned unchanged. Weights whose sizes disagree
// with their architecture come back with their sizes still wrong (the exporter refuses them).
CnnFloatWeights deployable_weights(const CnnFloatWeights& weights);

}  // namespace gpsplace::cnn
