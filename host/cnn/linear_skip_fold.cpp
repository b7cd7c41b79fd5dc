// Folding the linear skip into FC2 and FC3 (linear_skip_fold.hpp).
#include "cnn/linear_skip_fold.hpp"

namespace gpsplace::cnn {

CnnFloatWeights deployable_weights(const CnnFloatWeights& weights) {
  if (!weights.architecture.linear_skip) return weights;
  CnnFloatWeights out = weights;
  const size_t A = weights.architecture.action_dim, F2 = weights.architecture.fc2_outputs;
  const size_t N = weights.architecture.concat_inputs();
  out.architecture.linear_skip = false;
  out.skip_weight.clear();
  if (weights.skip_weight.size() != A * N || weights.fc3_weight.size() != A * F2) return out;  // refused later
  out.architecture.fc2_outputs = static_cast<uint32_t>(F2 + 2 * A);
  for (size_t a = 0; a < A; ++a) {  // rows S (units F2 .. F2+A-1)
    out.fc2_weight.insert(out.fc2_weight.end(), weights.skip_weight.begin() + a * N,
                          weights.skip_weight.begin() + (a + 1) * N);
  }
  for (size_t a = 0; a < A; ++a) {  // rows −S (units F2+A .. F2+2A-1)
    for (size_t n = 0; n < N; ++n) out.fc2_weight.push_back(-weights.skip_weight[a * N + n]);
  }
  out.fc2_bias.resize(F2 + 2 * A, 0.0f);
  out.fc3_weight.assign(A * (F2 + 2 * A), 0.0f);
  for (size_t a = 0; a < A; ++a) {
    for (size_t k = 0; k < F2; ++k) out.fc3_weight[a * (F2 + 2 * A) + k] = weights.fc3_weight[a * F2 + k];
    out.fc3_weight[a * (F2 + 2 * A) + F2 + a] = 1.0f;
    out.fc3_weight[a * (F2 + 2 * A) + F2 + A + a] = -1.0f;
  }
  return out;
}

}  // namespace gpsplace::cnn
