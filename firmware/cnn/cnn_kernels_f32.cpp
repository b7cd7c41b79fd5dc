// Float32 CNN kernels (cnn_kernels.hpp). Each output's terms are added in a fixed order and the
// loops over output channels are independent lanes, so a vectorising compiler may run them in
// SIMD registers without reassociating any sum: every target computes the same bits (the
// runtime is compiled with -ffp-contract=off, so no fused multiply-add either).
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {
namespace {

// Maximum output channels of the conv kernel's register accumulator (kCnnMaxConvChannels).
constexpr uint32_t kMaxAccumulators = 64;

// One output pixel of the 3x3 conv over the tap window [ky0, ky1) x [kx0, kx1) (the taps inside
// the image). kOut > 0 fixes the channel count at compile time (the accumulators then live in
// registers); kOut == 0 uses `out_channels`.
template <uint32_t kOut>
inline void conv_pixel(const float* in, uint32_t width, uint32_t in_channels,
                       const float* weights_hwio, const float* bias, uint32_t out_channels,
                       bool relu, uint32_t y, uint32_t x, uint32_t ky0, uint32_t ky1,
                       uint32_t kx0, uint32_t kx1, float* out) {
  const uint32_t n_out = kOut > 0 ? kOut : out_channels;
  float acc[kOut > 0 ? kOut : kMaxAccumulators];
  for (uint32_t o = 0; o < n_out; ++o) acc[o] = bias[o];
  for (uint32_t ky = ky0; ky < ky1; ++ky) {
    for (uint32_t kx = kx0; kx < kx1; ++kx) {
      const float* px = in + ((y + ky - 1) * width + (x + kx - 1)) * in_channels;
      const float* wt = weights_hwio + (ky * 3 + kx) * in_channels * n_out;
      for (uint32_t i = 0; i < in_channels; ++i) {
        const float v = px[i];
        const float* wrow = wt + i * n_out;
        for (uint32_t o = 0; o < n_out; ++o) acc[o] = acc[o] + v * wrow[o];
      }
    }
  }
  float* dst = out + (y * width + x) * n_out;
  if (relu) {
    for (uint32_t o = 0; o < n_out; ++o) dst[o] = acc[o] > 0.0f ? acc[o] : 0.0f;
  } else {
    for (uint32_t o = 0; o < n_out; ++o) dst[o] = acc[o];
  }
}

template <uint32_t kOut>
void conv3x3(const float* in, uint32_t height, uint32_t width, uint32_t in_channels,
             const float* weights_hwio, const float* bias, uint32_t out_channels, bool relu,
             float* out) {
  for (uint32_t y = 0; y < height; ++y) {
    const uint32_t ky0 = y == 0 ? 1 : 0;
    const uint32_t ky1 = y + 1 == height ? 2 : 3;
    for (uint32_t x = 0; x < width; ++x) {
      const uint32_t kx0 = x == 0 ? 1 : 0;
      const uint32_t kx1 = x + 1 == width ? 2 : 3;
      conv_pixel<kOut>(in, width, in_channels, weights_hwio, bias, out_channels, relu, y, x, ky0,
                       ky1, kx0, kx1, out);
    }
  }
}

}  // namespace

void cnn_conv3x3_f32(const float* in, uint32_t height, uint32_t width, uint32_t in_channels,
                     const float* weights_hwio, const float* bias, uint32_t out_channels,
                     bool relu, float* out) {
  // Specialisations for the channel counts of Table I (12, 10) and common powers of two.
  switch (out_channels) {
    case 8: conv3x3<8>(in, height, width, in_channels, weights_hwio, bias, 8, relu, out); break;
    case 10: conv3x3<10>(in, height, width, in_channels, weights_hwio, bias, 10, relu, out); break;
    case 12: conv3x3<12>(in, height, width, in_channels, weights_hwio, bias, 12, relu, out); break;
    case 16: conv3x3<16>(in, height, width, in_channels, weights_hwio, bias, 16, relu, out); break;
    default:
      conv3x3<0>(in, height, width, in_channels, weights_hwio, bias, out_channels, relu, out);
      break;
  }
}

void cnn_maxpool2x2_f32(const float* in, uint32_t height, uint32_t width, uint32_t channels,
                        float* out) {
  const uint32_t out_h = height / 2;
  const uint32_t out_w = width / 2;
  const uint32_t row = width * channels;
  for (uint32_t y = 0; y < out_h; ++y) {
    const float* r0 = in + (2 * y) * row;
    const float* r1 = r0 + row;
    float* dst = out + y * out_w * channels;
    for (uint32_t x = 0; x < out_w; ++x) {
      const float* a = r0 + 2 * x * channels;
      const float* b = r1 + 2 * x * channels;
      for (uint32_t c = 0; c < channels; ++c) {
        const float m0 = a[c] > a[c + channels] ? a[c] : a[c + channels];
        const float m1 = b[c] > b[c + channels] ? b[c] : b[c + channels];
        dst[x * channels + c] = m0 > m1 ? m0 : m1;
      }
    }
  }
}

void cnn_fully_connected_f32(const float* in, uint32_t n_in, const float* weights_io,
                             const float* bias, uint32_t n_out, bool relu, float* out) {
  for (uint32_t o = 0; o < n_out; ++o) out[o] = bias[o];
  for (uint32_t i = 0; i < n_in; ++i) {
    const float v = in[i];
    if (v == 0.0f) continue;  // after a ReLU about half the inputs are zero
    const float* wrow = weights_io + static_cast<size_t>(i) * n_out;
    for (uint32_t o = 0; o < n_out; ++o) out[o] = out[o] + v * wrow[o];
  }
  if (relu) cnn_relu_f32(out, n_out);
}

void cnn_relu_f32(float* x, uint32_t count) {
  for (uint32_t i = 0; i < count; ++i) x[i] = x[i] > 0.0f ? x[i] : 0.0f;
}

}  // namespace gpsplace
