// The 16-bit head's int16-input fully connected kernels (cnn_kernels.hpp, kCnnFormatInt8Head16
// in cnn_section.hpp): int8 weights against int16 activations, int32 accumulators — the section
// validator bounds every accumulator inside int32 for |x| <= 32768 — and the int8 kernels'
// requantisation rule with a 16-bit clamp. Portable C on every target: FC2 and FC3 are a few
// thousand multiply-accumulates per inference against the convs' millions (FC1, which reads
// the int8 features and can be large, is in the int8 kernel sets).
#include "cnn_kernels_s8_common.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {
namespace {

using cnn_detail::requantise_s16;

inline int32_t dot(const int16_t* x, const int8_t* w, uint32_t n) {
  int32_t sum = 0;
  for (uint32_t k = 0; k < n; ++k) sum += static_cast<int32_t>(w[k]) * static_cast<int32_t>(x[k]);
  return sum;
}

}  // namespace

void cnn_fully_connected_s16(const int16_t* in, uint32_t n_in, const int8_t* weights_oi,
                             const int32_t* bias, uint32_t n_out, const CnnRequantisation& requant,
                             int16_t* out) {
  for (uint32_t o = 0; o < n_out; ++o) {
    const int32_t acc = bias[o] + dot(in, weights_oi + static_cast<size_t>(o) * n_in, n_in);
    out[o] = requantise_s16(acc, o, requant);
  }
}

void cnn_fully_connected_s16_dequantise(const int16_t* in, uint32_t n_in, const int8_t* weights_oi,
                                        const int32_t* bias, uint32_t n_out,
                                        const float* output_scale, float* out) {
  for (uint32_t o = 0; o < n_out; ++o) {
    const int32_t acc = bias[o] + dot(in, weights_oi + static_cast<size_t>(o) * n_in, n_in);
    out[o] = output_scale[o] * static_cast<float>(acc);
  }
}

}  // namespace gpsplace
