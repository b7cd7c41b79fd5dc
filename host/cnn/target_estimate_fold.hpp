#pragma once
// The deployable form of a CNN policy trained with a target estimate (architecture.target_outputs
// = L > 0, cnn_architecture.hpp): the network estimates the target, p̂ = T f + t, from its image
// features f and reads the relative robot inputs as (x_j − x*_j(p̂))/s_j, x* = M p̂ + o.
//
// The blob and the runtime need not learn this: in normalised inputs z_j = (x_j − m_j)/s_j the
// relative input is c_j = z_j − (R p̂ + r)_j with R_jl = rel_j M_jl / s_j, r_j = rel_j (o_j − m_j)/s_j,
// linear in z and f, so FC2 (and a linear skip S) over [f, c] equal a plain FC2 over [f, z]:
//   W_f' = W_f − W_z R T,  W_z' = W_z,  b2' = b2 − W_z (R t + r)
// (W_f = 0 when FC2 did not read the features, architecture.image_to_fc2 = false); a skip's
// columns fold the same way and its constant goes to FC3's bias. Exact in real arithmetic,
// computed in double.
#include "cnn/cnn_float_weights.hpp"
#include "cnn/observation_normalisation.hpp"

namespace gpsplace::cnn {

// Weights without a target estimate are returned unchanged. Weights or a normalisation whose
// sizes disagree with the architecture come back with their sizes still wrong (the exporter
// refuses them).
CnnFloatWeights fold_target_estimate(const CnnFloatWeights& weights, const ObservationNormalisation& normalisation);

// What the blob holds: the target estimate and the linear skip (linear_skip_fold.hpp) folded.
CnnFloatWeights deployable_weights(const CnnFloatWeights& weights, const ObservationNormalisation& normalisation);

}  // namespace gpsplace::cnn
