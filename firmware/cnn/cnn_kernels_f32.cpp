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

#if defined(__x86_64__) || defined(__i386__)
// Host SIMD path (GCC vector extensions; an AVX2 clone is selected at load time where the CPU
// has it). Each lane is one output channel and computes exactly the scalar sequence
// acc = bias; acc = acc + v * w for the taps in (ky, kx, i) order, so the result is bit-identical
// to conv_pixel (and to targets that run the scalar code). kOut >= 8 channels are covered by
// 8-lane vectors at offsets 0, 8, ..., the last one moved back to kOut - 8: overlapping lanes
// are computed twice with identical results.
#define GPSPLACE_CNN_SIMD 1
typedef float F32x8 __attribute__((vector_size(32)));

// Unaligned 8-float loads and stores are written as memcpy at each use: a helper taking or
// returning F32x8 by value would change the ABI between the AVX2 and default clones.

constexpr uint32_t vector_offset(uint32_t j, uint32_t n_out) {
  return 8 * j + 8 <= n_out ? 8 * j : n_out - 8;
}

// Two horizontally adjacent interior output pixels (all 9 taps inside), sharing weight loads.
template <uint32_t kIn, uint32_t kOut>
inline void conv_pixel_pair_interior(const float* in, uint32_t width, const float* weights_hwio,
                                     const float* bias, bool relu, uint32_t y, uint32_t x,
                                     float* out) {
  constexpr uint32_t kVectors = (kOut + 7) / 8;
  F32x8 acc0[kVectors], acc1[kVectors];
  for (uint32_t j = 0; j < kVectors; ++j) {
    __builtin_memcpy(&acc0[j], bias + vector_offset(j, kOut), sizeof(F32x8));
    acc1[j] = acc0[j];
  }
  for (uint32_t ky = 0; ky < 3; ++ky) {
    const float* row = in + ((y + ky - 1) * width + (x - 1)) * kIn;
    for (uint32_t kx = 0; kx < 3; ++kx) {
      const float* p0 = row + kx * kIn;
      const float* p1 = p0 + kIn;
      const float* wt = weights_hwio + (ky * 3 + kx) * kIn * kOut;
      for (uint32_t i = 0; i < kIn; ++i) {
        const F32x8 v0 = F32x8{} + p0[i];
        const F32x8 v1 = F32x8{} + p1[i];
        for (uint32_t j = 0; j < kVectors; ++j) {
          F32x8 w;
          __builtin_memcpy(&w, wt + i * kOut + vector_offset(j, kOut), sizeof(w));
          acc0[j] = acc0[j] + v0 * w;
          acc1[j] = acc1[j] + v1 * w;
        }
      }
    }
  }
  const F32x8 zero = F32x8{};
  float* d0 = out + (y * width + x) * kOut;
  for (uint32_t j = 0; j < kVectors; ++j) {
    if (relu) {
      acc0[j] = acc0[j] > zero ? acc0[j] : zero;
      acc1[j] = acc1[j] > zero ? acc1[j] : zero;
    }
    __builtin_memcpy(d0 + vector_offset(j, kOut), &acc0[j], sizeof(F32x8));
    __builtin_memcpy(d0 + kOut + vector_offset(j, kOut), &acc1[j], sizeof(F32x8));
  }
}

// Clang cannot multiversion function templates: there the SIMD path uses the baseline ISA.
#if defined(__clang__)
#define GPSPLACE_CNN_CLONES
#else
#define GPSPLACE_CNN_CLONES __attribute__((target_clones("avx2", "default")))
#endif

template <uint32_t kIn, uint32_t kOut>
GPSPLACE_CNN_CLONES void conv3x3_simd(
    const float* in, uint32_t height, uint32_t width, const float* weights_hwio,
    const float* bias, bool relu, float* out) {
  for (uint32_t y = 0; y < height; ++y) {
    const bool interior_row = y > 0 && y + 1 < height;
    uint32_t x = 0;
    while (x < width) {
      if (interior_row && x > 0 && x + 2 < width) {
        conv_pixel_pair_interior<kIn, kOut>(in, width, weights_hwio, bias, relu, y, x, out);
        x += 2;
      } else {
        const uint32_t ky0 = y == 0 ? 1 : 0, ky1 = y + 1 == height ? 2 : 3;
        const uint32_t kx0 = x == 0 ? 1 : 0, kx1 = x + 1 == width ? 2 : 3;
        conv_pixel<kOut>(in, width, kIn, weights_hwio, bias, kOut, relu, y, x, ky0, ky1, kx0,
                         kx1, out);
        x += 1;
      }
    }
  }
}
#endif

template <uint32_t kOut>
void conv3x3(const float* in, uint32_t height, uint32_t width, uint32_t in_channels,
             const float* weights_hwio, const float* bias, uint32_t out_channels, bool relu,
             float* out) {
#ifdef GPSPLACE_CNN_SIMD
  // Table I's layers: Conv1 3 -> 12 and Conv2 12 -> 10.
  if (kOut == 12 && in_channels == 3) {
    conv3x3_simd<3, 12>(in, height, width, weights_hwio, bias, relu, out);
    return;
  }
  if (kOut == 10 && in_channels == 12) {
    conv3x3_simd<12, 10>(in, height, width, weights_hwio, bias, relu, out);
    return;
  }
#endif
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

float cnn_exp_nonpositive_f32(float x) {
  if (!(x >= -80.0f)) return 0.0f;  // also NaN
  if (x > 0.0f) x = 0.0f;
  // k = nearest integer to x log2(e), in [-115, 0]: the cast truncates toward zero, which for
  // x log2(e) - 1/2 <= 0 is the ceiling.
  const int32_t k = static_cast<int32_t>(x * 1.44269504088896341f - 0.5f);
  const float fk = static_cast<float>(k);
  // r = x - k ln 2 in two steps (0.693359375 has 9 significant bits: k * it is exact).
  float r = x - fk * 0.693359375f;
  r = r - fk * -2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float exp_r = p * (r * r) + r + 1.0f;
  const uint32_t bits = static_cast<uint32_t>(k + 127) << 23;  // 2^k, a normal float
  float two_k;
  __builtin_memcpy(&two_k, &bits, sizeof(two_k));
  return exp_r * two_k;
}

void cnn_soft_argmax_f32(const float* in, uint32_t height, uint32_t width, uint32_t channels,
                         float gain, float* out) {
  const uint32_t pixels = height * width;
  const int32_t x_span = static_cast<int32_t>(width) - 1;
  const int32_t y_span = static_cast<int32_t>(height) - 1;
  // One channel at a time (stride `channels` through the HWC map): its sums stay in registers.
  for (uint32_t c = 0; c < channels; ++c) {
    float peak = in[c];
    for (uint32_t p = 1; p < pixels; ++p) peak = in[p * channels + c] > peak ? in[p * channels + c] : peak;
    float sum = 0.0f, sum_x = 0.0f, sum_y = 0.0f;
    for (uint32_t y = 0; y < height; ++y) {
      const float* row = in + y * width * channels + c;
      float row_sum = 0.0f, row_x = 0.0f;
      for (uint32_t x = 0; x < width; ++x) {
        const float e = cnn_exp_nonpositive_f32(gain * (row[x * channels] - peak));
        row_sum = row_sum + e;
        row_x = row_x + e * static_cast<float>(2 * static_cast<int32_t>(x) - x_span);
      }
      sum = sum + row_sum;
      sum_x = sum_x + row_x;
      sum_y = sum_y + row_sum * static_cast<float>(2 * static_cast<int32_t>(y) - y_span);
    }
    out[2 * c] = sum_x / (sum * static_cast<float>(x_span));
    out[2 * c + 1] = sum_y / (sum * static_cast<float>(y_span));
  }
}

}  // namespace gpsplace
