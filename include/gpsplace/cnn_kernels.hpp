#pragma once
// The CNN policy's kernels, float32 and int8, on HWC activations (cnn_section.hpp gives the
// layouts). No checks: callers (cnn_infer, tests) pass consistent sizes. Outputs never alias
// inputs.
#include <stddef.h>
#include <stdint.h>

namespace gpsplace {

// ---- float32 ----

// 3x3 convolution, stride 1, "same" zero padding: out[y][x][o] = bias[o] +
// sum_{ky,kx,i} w[ky][kx][i][o] * in[y+ky-1][x+kx-1][i], terms added in (ky, kx, i) order;
// ReLU applied when `relu`. in: h x w x cin, weights HWIO, out: h x w x cout.
void cnn_conv3x3_f32(const float* in, uint32_t height, uint32_t width, uint32_t in_channels,
                     const float* weights_hwio, const float* bias, uint32_t out_channels,
                     bool relu, float* out);

// 2x2 max-pool, stride 2, floor: in h x w x c, out (h/2) x (w/2) x c.
void cnn_maxpool2x2_f32(const float* in, uint32_t height, uint32_t width, uint32_t channels,
                        float* out);

// Fully connected: out[o] = bias[o] + sum_i w[i][o] * in[i], terms in i order (zero inputs
// skipped: they add nothing); ReLU when `relu`. weights input-major [n_in][n_out].
void cnn_fully_connected_f32(const float* in, uint32_t n_in, const float* weights_io,
                             const float* bias, uint32_t n_out, bool relu, float* out);

// x = max(x, 0) in place.
void cnn_relu_f32(float* x, uint32_t count);

// exp(x) for x <= 0, 0 below -80 (then exp(x) < 2e-35, and 2^k stays a normal float), from +
// and * alone (Cephes' range reduction x = k ln 2 + r and degree-6 polynomial, under 2 ulp), so
// that every target computes the same bits, unlike each C library's expf.
float cnn_exp_nonpositive_f32(float x);

// Spatial soft-argmax (cnn_section.hpp) of an HWC map, height, width >= 2: per channel c,
// e(y,x) = exp(gain (a(y,x,c) - max a)), S = sum e, X = sum e (2x - (W-1)), Y = sum e (2y - (H-1)),
// out[2c] = X / (S (W-1)), out[2c+1] = Y / (S (H-1)). Sums run row by row (a row's terms first,
// then the row's partial sum: fewer rounding steps than one running sum). gain > 0.
void cnn_soft_argmax_f32(const float* in, uint32_t height, uint32_t width, uint32_t channels,
                         float gain, float* out);

// ---- int8 ----

// Requantisation of one layer's outputs: q = clamp(zero_point + rescale(acc, M[c], shift[c]),
// activation_min, 127) (cnn_fixed_point.hpp).
struct CnnRequantisation {
  const int32_t* multiplier;  // [n_out]
  const int32_t* shift;       // [n_out]
  int32_t output_zero_point;
  int32_t activation_min;     // output_zero_point with a fused ReLU, else -128
};

// Two implementations of the int8 kernels, one compiled per target (firmware/cnn/CMakeLists.txt):
// portable C (cnn_kernels_s8.cpp: the reference, and the host build) and the Cortex-M4 DSP
// extension (cnn_kernels_s8_dsp.cpp: SXTB16 / SMLAD). Both give the same bits: integer sums are
// exact and requantisation is the one rule of cnn_fixed_point.hpp.

// Bytes of scratch memory cnn_conv3x3_s8 may use for an input `width` pixels wide (im2col
// columns, sign-extended weights, requantisation constants; cnn_conv_s8_scratch.hpp). The same
// on every target, whichever kernels it compiles, so an arena sized on the host fits the device.
size_t cnn_conv3x3_s8_scratch_bytes(uint32_t width, uint32_t in_channels, uint32_t out_channels);

// 3x3 conv, same padding: acc = bias[o] + sum w[o][ky][kx][i] * (in[..] - input_zero_point)
// over the taps inside the image (padding is the real value 0, i.e. q = input_zero_point).
// `scratch`: cnn_conv3x3_s8_scratch_bytes(width, in_channels, out_channels) bytes, 8-byte
// aligned, not overlapping in or out; its contents are not preserved between calls.
void cnn_conv3x3_s8(const int8_t* in, uint32_t height, uint32_t width, uint32_t in_channels,
                    int32_t input_zero_point, const int8_t* weights_ohwi, const int32_t* bias,
                    uint32_t out_channels, const CnnRequantisation& requant, void* scratch,
                    int8_t* out);

// 2x2 max-pool on int8 (same scale in and out: the max commutes with the affine map).
void cnn_maxpool2x2_s8(const int8_t* in, uint32_t height, uint32_t width, uint32_t channels,
                       int8_t* out);

// Fully connected, requantised: acc = bias[o] + sum_i w[o][i] * in[i] (input zero point folded
// into the bias). weights output-major [n_out][n_in].
void cnn_fully_connected_s8(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                            const int32_t* bias, uint32_t n_out, const CnnRequantisation& requant,
                            int8_t* out);

// Fully connected to float: out[o] = output_scale[o] * (bias[o] + sum_i w[o][i] * in[i]).
void cnn_fully_connected_s8_dequantise(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                                       const int32_t* bias, uint32_t n_out,
                                       const float* output_scale, float* out);

// Spatial soft-argmax on int8 (cnn_section.hpp): per channel c with peak m = max q,
// e = exp_table[m - q] (fixed point, exp_table[0] = kCnnSoftArgmaxTableOne, non-increasing),
// exact 64-bit sums S, X, Y as in cnn_soft_argmax_f32, and out[2c] = quantise(X / (S (W-1))),
// out[2c+1] = quantise(Y / (S (H-1))), quantise(f) = clamp(round_half_away(f / out_scale) +
// out_zero_point, -128, 127), one float division per coordinate. height, width >= 2,
// height * width <= 2^20.
void cnn_soft_argmax_s8(const int8_t* in, uint32_t height, uint32_t width, uint32_t channels,
                        const uint32_t* exp_table, float out_scale, int32_t out_zero_point,
                        int8_t* out);

// x = max(x, zero_point) in place: ReLU in the quantised domain.
void cnn_relu_s8(int8_t* x, uint32_t count, int32_t zero_point);

// ---- the 16-bit head (kCnnFormatInt8Head16, cnn_section.hpp) ----
// Requantisation as for int8, clamped to [activation_min, 32767]; the int16 tensors have zero
// point 0 (requant.output_zero_point 0).

// Fully connected, int8 input (zero point folded into the bias, as cnn_fully_connected_s8) to
// int16 output: FC1 writing into the int16 concat. In both int8 kernel sets (portable and DSP:
// FC1 reads the flattened map, 2.6 million multiply-accumulates in Table I at 200x200).
void cnn_fully_connected_s8_to_s16(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                                   const int32_t* bias, uint32_t n_out,
                                   const CnnRequantisation& requant, int16_t* out);

// Fully connected, int16 input: acc = bias[o] + sum_i w[o][i] * in[i], requantised to int16.
// This and the next: portable C on every target (cnn_kernels_s16.cpp; FC2 and FC3 are a few
// thousand multiply-accumulates).
void cnn_fully_connected_s16(const int16_t* in, uint32_t n_in, const int8_t* weights_oi,
                             const int32_t* bias, uint32_t n_out, const CnnRequantisation& requant,
                             int16_t* out);

// Fully connected, int16 input, to float: out[o] = output_scale[o] * (bias[o] + sum_i w[o][i] in[i]).
void cnn_fully_connected_s16_dequantise(const int16_t* in, uint32_t n_in, const int8_t* weights_oi,
                                        const int32_t* bias, uint32_t n_out,
                                        const float* output_scale, float* out);

// The soft-argmax of cnn_soft_argmax_s8 with int16 output: quantise(f) = clamp(round_half_away(
// f / out_scale), -32768, 32767) (zero point 0).
void cnn_soft_argmax_s8_to_s16(const int8_t* in, uint32_t height, uint32_t width,
                               uint32_t channels, const uint32_t* exp_table, float out_scale,
                               int16_t* out);

}  // namespace gpsplace
