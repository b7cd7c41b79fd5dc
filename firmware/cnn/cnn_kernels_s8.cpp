// Int8 CNN kernels (cnn_kernels.hpp), portable C: the reference implementation, compiled for
// the host and for targets without the DSP extension (cnn_kernels_s8_dsp.cpp is the Cortex-M4
// one). Integer sums are exact, so their order is free; the inner loops are contiguous int8 dot
// products (HWC activations, OHWI / output-major weights), which a host compiler vectorises.
// The section validator bounds every accumulator inside int32 (so no partial sum overflows
// either). The conv's scratch is not used here.
#include "cnn_kernels_s8_common.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {
namespace {

using cnn_detail::requantise;

// sum_k w[k] * (x[k] - zero_point) over n contiguous elements.
inline int32_t dot_offset_s8(const int8_t* x, const int8_t* w, uint32_t n, int32_t zero_point) {
  int32_t sum = 0;
  for (uint32_t k = 0; k < n; ++k) {
    sum += static_cast<int32_t>(w[k]) * (static_cast<int32_t>(x[k]) - zero_point);
  }
  return sum;
}

inline int32_t dot_s8(const int8_t* x, const int8_t* w, uint32_t n) {
  int32_t sum = 0;
  for (uint32_t k = 0; k < n; ++k) sum += static_cast<int32_t>(w[k]) * static_cast<int32_t>(x[k]);
  return sum;
}

// One output pixel of the int8 conv over the taps [ky0, ky1) x [kx0, kx1). kIn > 0 fixes the
// input channel count at compile time (interior pixels of Table I's layers: every kernel row is
// then a fixed-length dot product the compiler unrolls and vectorises).
template <uint32_t kIn>
inline void conv_pixel_s8(const int8_t* in, uint32_t width, uint32_t in_channels,
                          int32_t input_zero_point, const int8_t* weights_ohwi,
                          const int32_t* bias, uint32_t out_channels,
                          const CnnRequantisation& requant, uint32_t y, uint32_t x, uint32_t ky0,
                          uint32_t ky1, uint32_t kx0, uint32_t kx1, int8_t* out) {
  const uint32_t n_in = kIn > 0 ? kIn : in_channels;
  const uint32_t kernel_row = 3 * n_in;   // weights of one ky row, per output channel
  const uint32_t kernel = 3 * kernel_row;  // weights per output channel
  const uint32_t run = (kx1 - kx0) * n_in;  // contiguous bytes per kernel row
  int8_t* dst = out + (y * width + x) * out_channels;
  for (uint32_t o = 0; o < out_channels; ++o) {
    const int8_t* wo = weights_ohwi + o * kernel;
    int32_t acc = bias[o];
    for (uint32_t ky = ky0; ky < ky1; ++ky) {
      const int8_t* px = in + ((y + ky - 1) * width + (x + kx0 - 1)) * n_in;
      const int8_t* w = wo + ky * kernel_row + kx0 * n_in;
      if (kIn > 0 && kx0 == 0 && kx1 == 3) {
        acc += dot_offset_s8(px, w, 3 * kIn, input_zero_point);  // constant trip count
      } else {
        acc += dot_offset_s8(px, w, run, input_zero_point);
      }
    }
    dst[o] = requantise(acc, o, requant);
  }
}

template <uint32_t kIn>
void conv3x3_s8(const int8_t* in, uint32_t height, uint32_t width, uint32_t in_channels,
                int32_t input_zero_point, const int8_t* weights_ohwi, const int32_t* bias,
                uint32_t out_channels, const CnnRequantisation& requant, int8_t* out) {
  for (uint32_t y = 0; y < height; ++y) {
    const uint32_t ky0 = y == 0 ? 1 : 0;
    const uint32_t ky1 = y + 1 == height ? 2 : 3;
    for (uint32_t x = 0; x < width; ++x) {
      const uint32_t kx0 = x == 0 ? 1 : 0;
      const uint32_t kx1 = x + 1 == width ? 2 : 3;
      conv_pixel_s8<kIn>(in, width, in_channels, input_zero_point, weights_ohwi, bias,
                         out_channels, requant, y, x, ky0, ky1, kx0, kx1, out);
    }
  }
}

}  // namespace

void cnn_conv3x3_s8(const int8_t* in, uint32_t height, uint32_t width, uint32_t in_channels,
                    int32_t input_zero_point, const int8_t* weights_ohwi, const int32_t* bias,
                    uint32_t out_channels, const CnnRequantisation& requant, void* scratch,
                    int8_t* out) {
  (void)scratch;
  // Specialisations for Table I's input channel counts (3: RGB, 12: Conv1's output).
  switch (in_channels) {
    case 3:
      conv3x3_s8<3>(in, height, width, 3, input_zero_point, weights_ohwi, bias, out_channels,
                    requant, out);
      break;
    case 12:
      conv3x3_s8<12>(in, height, width, 12, input_zero_point, weights_ohwi, bias, out_channels,
                     requant, out);
      break;
    default:
      conv3x3_s8<0>(in, height, width, in_channels, input_zero_point, weights_ohwi, bias,
                    out_channels, requant, out);
      break;
  }
}

void cnn_maxpool2x2_s8(const int8_t* in, uint32_t height, uint32_t width, uint32_t channels,
                       int8_t* out) {
  cnn_detail::maxpool2x2_s8_windows(in, height, width, channels, out,
                                    [channels](const int8_t* a, const int8_t* b, int8_t* d) {
                                      cnn_detail::maxpool_window_s8(a, b, channels, channels, d);
                                    });
}

void cnn_fully_connected_s8(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                            const int32_t* bias, uint32_t n_out, const CnnRequantisation& requant,
                            int8_t* out) {
  for (uint32_t o = 0; o < n_out; ++o) {
    const int32_t acc = bias[o] + dot_s8(in, weights_oi + static_cast<size_t>(o) * n_in, n_in);
    out[o] = requantise(acc, o, requant);
  }
}

void cnn_fully_connected_s8_to_s16(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                                   const int32_t* bias, uint32_t n_out,
                                   const CnnRequantisation& requant, int16_t* out) {
  for (uint32_t o = 0; o < n_out; ++o) {
    const int32_t acc = bias[o] + dot_s8(in, weights_oi + static_cast<size_t>(o) * n_in, n_in);
    out[o] = cnn_detail::requantise_s16(acc, o, requant);
  }
}

void cnn_fully_connected_s8_dequantise(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                                       const int32_t* bias, uint32_t n_out,
                                       const float* output_scale, float* out) {
  for (uint32_t o = 0; o < n_out; ++o) {
    const int32_t acc = bias[o] + dot_s8(in, weights_oi + static_cast<size_t>(o) * n_in, n_in);
    out[o] = output_scale[o] * static_cast<float>(acc);
  }
}

}  // namespace gpsplace
