#pragma once
// The quadratic cost model the trajectory optimiser uses, from costs evaluated on samples
// (the public GPS convention). For each sample n and step t, with ŷ = [x̂_t; û_t] the sample's
// state-action, g = [lx; lu] and H = [lxx luxᵀ; lux luu] its derivatives and l its value, the
// second-order Taylor expansion about ŷ is rewritten about the origin:
//     c(y) ≈ l + gᵀ(y − ŷ) + ½ (y − ŷ)ᵀ H (y − ŷ) = ½ yᵀ H y + (g − H ŷ)ᵀ y + (l − gᵀŷ + ½ ŷᵀ H ŷ).
// Cm, cv, cc are the averages over the samples of H, g − H ŷ, l − gᵀŷ + ½ ŷᵀ H ŷ.
#include <vector>

#include "cost_derivatives.hpp"
#include "quadratic_cost.hpp"
#include "sample_batch.hpp"
#include "status.hpp"

namespace gpsplace::gps {

// per_sample[n] are the derivatives along batch sample n. `mean_sample_cost` (optional, T)
// receives the average over samples of l_t — the actual cost of the samples, for step
// adjustment. kInvalidInput on size mismatches.
Status expand_cost_about_samples(const SampleBatch& batch,
                                 const std::vector<CostDerivatives>& per_sample,
                                 QuadraticCost* out, Eigen::VectorXd* mean_sample_cost = nullptr);

}  // namespace gpsplace::gps
