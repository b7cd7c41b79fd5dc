// Folding the target estimate into FC2 (target_estimate_fold.hpp).
#include "cnn/target_estimate_fold.hpp"

#include <vector>

#include "cnn/linear_skip_fold.hpp"

namespace gpsplace::cnn {

namespace {

// Folds the rows of one linear map over [f, c] (W: rows × inputs, inputs = Nf + J with the
// features, J without) into rows over [f, z] (rows × (Nf + J)); returns the constant each row
// gains, −W_z (R t + r), through *shift. G = R T [J][Nf], g = R t + r [J].
std::vector<float> fold_rows(const std::vector<float>& W, size_t rows, size_t Nf, size_t J, bool with_features,
                             const std::vector<double>& G, const std::vector<double>& g, std::vector<double>* shift) {
  const size_t in = (with_features ? Nf : 0) + J;
  std::vector<float> out(rows * (Nf + J), 0.0f);
  shift->assign(rows, 0.0);
  for (size_t u = 0; u < rows; ++u) {
    const float* w = W.data() + u * in;
    const float* wz = w + (with_features ? Nf : 0);
    for (size_t f = 0; f < Nf; ++f) {
      double v = with_features ? w[f] : 0.0;
      for (size_t j = 0; j < J; ++j) v -= static_cast<double>(wz[j]) * G[j * Nf + f];
      out[u * (Nf + J) + f] = static_cast<float>(v);
    }
    for (size_t j = 0; j < J; ++j) {
      out[u * (Nf + J) + Nf + j] = wz[j];
      (*shift)[u] -= static_cast<double>(wz[j]) * g[j];
    }
  }
  return out;
}

}  // namespace

CnnFloatWeights fold_target_estimate(const CnnFloatWeights& w, const ObservationNormalisation& n) {
  const CnnArchitecture& a = w.architecture;
  if (a.target_outputs == 0) return w;
  CnnFloatWeights out = w;
  out.architecture.target_outputs = 0;
  out.architecture.image_to_fc2 = true;
  out.target_weight.clear();
  out.target_bias.clear();
  out.target_points_map.clear();
  out.target_points_offset.clear();
  out.relative_input.clear();
  const size_t L = a.target_outputs, J = a.joint_dim, Nf = a.image_feature_count();
  const size_t F2 = a.fc2_outputs, A = a.action_dim, in = a.fc2_inputs();
  const bool sizes_ok = w.target_weight.size() == L * Nf && w.target_bias.size() == L &&
                        w.target_points_map.size() == J * L && w.target_points_offset.size() == J &&
                        w.relative_input.size() == J && n.joint_mean.size() == J && n.joint_std.size() == J &&
                        w.fc2_weight.size() == F2 * in && w.fc2_bias.size() == F2 && w.fc3_bias.size() == A &&
                        (!a.linear_skip || w.skip_weight.size() == A * in);
  if (!sizes_ok) {
    out.fc2_weight.clear();  // refused later: the sizes stay wrong
    return out;
  }
  // R (J×L), r (J), then G = R T (J×Nf), g = R t + r.
  std::vector<double> G(J * Nf, 0.0), g(J, 0.0);
  for (size_t j = 0; j < J; ++j) {
    if (w.relative_input[j] == 0.0f) continue;
    const double s = n.joint_std[j];
    g[j] = (static_cast<double>(w.target_points_offset[j]) - n.joint_mean[j]) / s;
    for (size_t l = 0; l < L; ++l) {
      const double R = w.target_points_map[j * L + l] / s;
      g[j] += R * w.target_bias[l];
      for (size_t f = 0; f < Nf; ++f) G[j * Nf + f] += R * w.target_weight[l * Nf + f];
    }
  }
  std::vector<double> shift;
  out.fc2_weight = fold_rows(w.fc2_weight, F2, Nf, J, a.image_to_fc2, G, g, &shift);
  for (size_t u = 0; u < F2; ++u) out.fc2_bias[u] = static_cast<float>(w.fc2_bias[u] + shift[u]);
  if (a.linear_skip) {
    out.skip_weight = fold_rows(w.skip_weight, A, Nf, J, a.image_to_fc2, G, g, &shift);
    for (size_t k = 0; k < A; ++k) out.fc3_bias[k] = static_cast<float>(w.fc3_bias[k] + shift[k]);
  }
  return out;
}

CnnFloatWeights deployable_weights(const CnnFloatWeights& weights, const ObservationNormalisation& normalisation) {
  return deployable_weights(fold_target_estimate(weights, normalisation));
}

}  // namespace gpsplace::cnn
