#pragma once
// Internal: the pieces the two int8 kernel sets share (cnn_kernels_s8.cpp, portable C, and
// cnn_kernels_s8_dsp.cpp, Cortex-M4 DSP extension): requantisation of one output and the loop of
// the 2x2 max-pool.
#include "gpsplace/cnn_fixed_point.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {
namespace cnn_detail {

// q = clamp(z_out + rescale(acc, M[c], shift[c]), lo, 127) (CnnRequantisation).
inline int8_t requantise(int32_t acc, uint32_t channel, const CnnRequantisation& rq) {
  int32_t q = rq.output_zero_point + cnn_rescale(acc, rq.multiplier[channel], rq.shift[channel]);
  if (q < rq.activation_min) q = rq.activation_min;
  if (q > 127) q = 127;
  return static_cast<int8_t>(q);
}

// The 16-bit head's requantisation: q = clamp(z_out + rescale(acc, M[c], shift[c]), lo, 32767)
// (z_out = 0 for its int16 tensors).
inline int16_t requantise_s16(int32_t acc, uint32_t channel, const CnnRequantisation& rq) {
  int32_t q = rq.output_zero_point + cnn_rescale(acc, rq.multiplier[channel], rq.shift[channel]);
  if (q < rq.activation_min) q = rq.activation_min;
  if (q > 32767) q = 32767;
  return static_cast<int16_t>(q);
}

// d[c] = max of the 2x2 window for c < count: a, b point at channel 0 of the window's left pixel
// in its top and bottom row; the right pixel is `channels` further.
inline void maxpool_window_s8(const int8_t* a, const int8_t* b, uint32_t count, uint32_t channels,
                              int8_t* d) {
  for (uint32_t c = 0; c < count; ++c) {
    const int8_t m0 = a[c] > a[c + channels] ? a[c] : a[c + channels];
    const int8_t m1 = b[c] > b[c + channels] ? b[c] : b[c + channels];
    d[c] = m0 > m1 ? m0 : m1;
  }
}

// 2x2 max-pool, stride 2, floor (cnn_maxpool2x2_s8): window(a, b, d) for every output pixel, with
// a, b, d as for maxpool_window_s8.
template <typename Window>
inline void maxpool2x2_s8_windows(const int8_t* in, uint32_t height, uint32_t width,
                                  uint32_t channels, int8_t* out, Window window) {
  const uint32_t out_h = height / 2;
  const uint32_t out_w = width / 2;
  const uint32_t row = width * channels;
  for (uint32_t y = 0; y < out_h; ++y) {
    const int8_t* r0 = in + (2 * y) * row;
    const int8_t* r1 = r0 + row;
    int8_t* dst = out + y * out_w * channels;
    for (uint32_t x = 0; x < out_w; ++x) {
      window(r0 + 2 * x * channels, r1 + 2 * x * channels, dst + x * channels);
    }
  }
}

}  // namespace cnn_detail
}  // namespace gpsplace
