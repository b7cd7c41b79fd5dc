// The parts of the int8 kernel set (cnn_kernels.hpp) that are the same whichever
// implementation a target compiles (cnn_kernels_s8.cpp or cnn_kernels_s8_dsp.cpp).
#include "cnn_conv_s8_scratch.hpp"
#include "gpsplace/cnn_fixed_point.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {

size_t cnn_conv3x3_s8_scratch_bytes(uint32_t width, uint32_t in_channels, uint32_t out_channels) {
  return cnn_detail::conv_s8_scratch_layout(width, in_channels, out_channels).total_bytes;
}

namespace {

int8_t quantise_feature_point_s8(float f, float scale, int32_t zero_point) {
  const int32_t q = cnn_round_clamp(f / scale, -1024, 1024) + zero_point;
  return static_cast<int8_t>(q < -128 ? -128 : (q > 127 ? 127 : q));
}

// The soft-argmax's sums and its one float division per coordinate (cnn_soft_argmax_s8);
// store(k, f) quantises coordinate k = 2c (x) or 2c + 1 (y) into the caller's output type.
// Forced inline: left to itself GCC for the Cortex-M4 keeps one out-of-line copy per caller
// whose pixel loop costs 7 300 more instructions per soft-argmax network (gpsplace_cnn_bench:
// 1.54 instead of 1.49 per MAC).
template <typename Store>
__attribute__((always_inline)) inline void soft_argmax_s8_coordinates(const int8_t* in, uint32_t height, uint32_t width,
                                uint32_t channels, const uint32_t* exp_table, Store store) {
  const uint32_t pixels = height * width;
  const int32_t x_span = static_cast<int32_t>(width) - 1;
  const int32_t y_span = static_cast<int32_t>(height) - 1;
  for (uint32_t c = 0; c < channels; ++c) {
    int32_t peak = in[c];
    for (uint32_t p = 1; p < pixels; ++p) peak = in[p * channels + c] > peak ? in[p * channels + c] : peak;
    // e <= 2^24 and at most 2^20 pixels: S < 2^44, |X|, |Y| < 2^55.
    int64_t sum = 0, sum_x = 0, sum_y = 0;
    for (uint32_t y = 0; y < height; ++y) {
      const int8_t* row = in + y * width * channels + c;
      int64_t row_sum = 0;
      for (uint32_t x = 0; x < width; ++x) {
        const int64_t e = exp_table[peak - row[x * channels]];
        row_sum += e;
        sum_x += e * (2 * static_cast<int32_t>(x) - x_span);
      }
      sum += row_sum;
      sum_y += row_sum * (2 * static_cast<int32_t>(y) - y_span);
    }
    store(2 * c, static_cast<float>(sum_x) / static_cast<float>(sum * x_span));
    store(2 * c + 1, static_cast<float>(sum_y) / static_cast<float>(sum * y_span));
  }
}

}  // namespace

// Not a multiply-accumulate loop (one table load and three integer adds per pixel and channel):
// plain C on every target.
void cnn_soft_argmax_s8(const int8_t* in, uint32_t height, uint32_t width, uint32_t channels,
                        const uint32_t* exp_table, float out_scale, int32_t out_zero_point,
                        int8_t* out) {
  soft_argmax_s8_coordinates(in, height, width, channels, exp_table, [&](uint32_t k, float f) {
    out[k] = quantise_feature_point_s8(f, out_scale, out_zero_point);
  });
}

void cnn_soft_argmax_s8_to_s16(const int8_t* in, uint32_t height, uint32_t width,
                               uint32_t channels, const uint32_t* exp_table, float out_scale,
                               int16_t* out) {
  soft_argmax_s8_coordinates(in, height, width, channels, exp_table, [&](uint32_t k, float f) {
    out[k] = static_cast<int16_t>(cnn_round_clamp(f / out_scale, -32768, 32767));
  });
}

// Not on the inference path (requantisation fuses the ReLU); plain C on every target.
void cnn_relu_s8(int8_t* x, uint32_t count, int32_t zero_point) {
  const int8_t z = static_cast<int8_t>(zero_point);
  for (uint32_t i = 0; i < count; ++i) x[i] = x[i] > z ? x[i] : z;
}

}  // namespace gpsplace
