// Fitting the observation normalisation (observation_normalisation.hpp).
#include "cnn/observation_normalisation.hpp"

#include <algorithm>
#include <cmath>

namespace gpsplace::cnn {

ObservationNormalisation identity_normalisation(const CnnArchitecture& arch) {
  ObservationNormalisation n;
  n.joint_mean.assign(arch.joint_dim, 0.0f);
  n.joint_std.assign(arch.joint_dim, 1.0f);
  n.image_mean.assign(arch.image_channels, 0.0f);
  n.image_std.assign(arch.image_channels, 1.0f);
  return n;
}

ObservationNormalisation fit_observation_normalisation(const CnnArchitecture& arch,
                                                       const uint8_t* images,
                                                       const float* joint_info, size_t count,
                                                       ImageNormalisation image_mode,
                                                       float min_std) {
  ObservationNormalisation n = identity_normalisation(arch);
  if (count == 0) return n;
  const size_t J = arch.joint_dim, C = arch.image_channels;
  for (size_t k = 0; k < J; ++k) {
    double sum = 0.0, sum_sq = 0.0;
    for (size_t s = 0; s < count; ++s) {
      const double v = joint_info[s * J + k];
      sum += v;
      sum_sq += v * v;
    }
    const double mean = sum / count;
    const double var = std::max(0.0, sum_sq / count - mean * mean);
    n.joint_mean[k] = static_cast<float>(mean);
    n.joint_std[k] = std::max(min_std, static_cast<float>(std::sqrt(var)));
  }
  // Pixel sums per channel, in units of the byte value (exact in 64-bit integers).
  std::vector<uint64_t> sum(C, 0), sum_sq(C, 0);
  const size_t pixels = static_cast<size_t>(arch.image_height) * arch.image_width * count;
  for (size_t p = 0; p < pixels; ++p) {
    for (size_t c = 0; c < C; ++c) {
      const uint64_t v = images[p * C + c];
      sum[c] += v;
      sum_sq[c] += v * v;
    }
  }
  auto stats = [&](uint64_t s, uint64_t s2, double n_values, float* mean_out, float* std_out) {
    const double mean = static_cast<double>(s) / n_values;
    const double var = std::max(0.0, static_cast<double>(s2) / n_values - mean * mean);
    *mean_out = static_cast<float>(mean / 255.0);
    *std_out = std::max(min_std, static_cast<float>(std::sqrt(var) / 255.0));
  };
  if (image_mode == ImageNormalisation::kPerChannel) {
    for (size_t c = 0; c < C; ++c) {
      stats(sum[c], sum_sq[c], static_cast<double>(pixels), &n.image_mean[c], &n.image_std[c]);
    }
  } else {
    uint64_t s = 0, s2 = 0;
    for (size_t c = 0; c < C; ++c) {
      s += sum[c];
      s2 += sum_sq[c];
    }
    float mean = 0.0f, sd = 1.0f;
    stats(s, s2, static_cast<double>(pixels * C), &mean, &sd);
    std::fill(n.image_mean.begin(), n.image_mean.end(), mean);
    std::fill(n.image_std.begin(), n.image_std.end(), sd);
  }
  return n;
}

}  // namespace gpsplace::cnn
