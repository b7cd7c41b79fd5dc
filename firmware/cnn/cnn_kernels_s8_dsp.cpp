// Int8 CNN kernels (cnn_kernels.hpp) for the Cortex-M4 DSP extension (ARMv7E-M: SXTB16,
// SXTAB16, SMLAD, SSUB8/SEL), compiled instead of the portable cnn_kernels_s8.cpp where the
// compiler targets it (firmware/cnn/CMakeLists.txt). On the host the same source builds against
// an exact C model of those instructions (cnn_dsp_intrinsics.hpp) for the shared kernel tests.
//
// Same bits as the portable kernels: every accumulator is the same exact int32 sum (the section
// validator bounds |bias| + max|x| * sum|w| inside int32, so no partial sum in any order
// overflows), only the order of its terms differs, and requantisation is the shared fixed-point
// rule (cnn_fixed_point.hpp) in its fused form.
//
// Cost model (what the instruction counts under qemu -icount measure): SMLAD does two 16 x 16
// multiply-accumulates, so a MAC costs half an SMLAD plus its share of loads, sign extensions
// and requantisation. Convolution, im2col + 2 x 2 register blocking:
//   * weights: per call, the OHWI int8 weights are sign-extended once into q15 rows of
//     Kp = round_up(9 * Cin, 4) elements (zero padded) in the scratch (cnn_conv_s8_scratch.hpp);
//   * activations: each input row is converted once to x - z_in in q15 (SXTAB16) into a window
//     of three rows with one zero pixel each side: "same" padding is the real value 0, i.e.
//     x - z_in = 0, and the rows above and below the image are zero rows;
//   * per pair of output pixels and pair of output channels, 4 accumulators; per 4 taps two
//     LDRD of weights, two LDRD of activations and 8 SMLAD: 12 instructions per 16 MACs
//     (mac_2x2_taps4, an asm block). With Cin fixed at compile time (Table I's 3 and 12) the
//     tap loop is fully unrolled with immediate offsets. With Cin % 4 == 0 the activations are
//     read from the window in place; otherwise the two im2col columns (k = (ky*3 + kx)*Cin + i)
//     are first copied out of it;
//   * requantisation of the block: per output 7 instructions (requantise_relu_store_2x2);
//   * an odd channel count adds a zero dummy channel, an odd width a stale second column;
//     neither result is stored.
// Fully connected: weights are read in place from the blob (too many to copy), 4 int8 per LDR,
// sign-extended by SXTB16 into (w0, w2) and (w1, w3); the input word gets the same split, so two
// SMLAD pair the right terms; 4 output rows share each input word (23 instructions + 2 of loop
// per 16 MACs). On the golden 16x16 network: 1.38 instructions per MAC in all (conv1 1.5, conv2
// 1.0, FC 1.7, each with its per-call setup), against 7.3 for the portable kernels (README).
#include <string.h>

#include "cnn_conv_s8_scratch.hpp"
#include "cnn_dsp_intrinsics.hpp"
#include "cnn_kernels_s8_common.hpp"
#include "gpsplace/cnn_fixed_point.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {
namespace {

using namespace cnn_dsp;
using cnn_detail::ConvChannelRequant;
using cnn_detail::ConvS8ScratchLayout;

// ---- memory access: 32-bit words through memcpy (no aliasing assumptions; unaligned LDR and
// STR are legal on the Cortex-M4). Scratch q15 arrays are 4-byte aligned at even indices, which
// lets the compiler pair two loads into one LDRD.

inline uint32_t load32(const void* p) {
  uint32_t v;
  memcpy(&v, p, 4);
  return v;
}

inline void store32(void* p, uint32_t v) { memcpy(p, &v, 4); }

// Four q15 at a 4-byte aligned address, as two words (one LDRD): lo = (p[0], p[1]),
// hi = (p[2], p[3]).
struct Q15x4 {
  uint32_t lo, hi;
};
inline Q15x4 load_q15x4(const int16_t* p) {
  uint64_t v;
  memcpy(&v, __builtin_assume_aligned(p, 4), 8);
  return Q15x4{static_cast<uint32_t>(v), static_cast<uint32_t>(v >> 32)};
}

// dst[i] = src[i] - zero_point in q15 ([-255, 255]) for i < n. Per 4 elements: LDR, two SXTAB16
// ((x0, x2) and (x1, x3) minus z), two halfword packs back to element order, two STR.
void widen_s8(const int8_t* src, uint32_t n, int32_t zero_point, int16_t* dst) {
  const uint32_t minus_z = dup16(-zero_point);
  const int8_t* const end4 = src + (n & ~3u);
  while (src != end4) {
    const uint32_t x = load32(src);
    src += 4;
    const uint32_t even = sxtab16(minus_z, x);
    const uint32_t odd = sxtab16_ror8(minus_z, x);
    store32(dst, pack_lo_lo(even, odd));
    store32(dst + 2, pack_hi_hi(even, odd));
    dst += 4;
  }
  for (uint32_t i = 0; i < (n & 3u); ++i) dst[i] = static_cast<int16_t>(src[i] - zero_point);
}

// n even, dst 4-byte aligned.
void zero_q15(int16_t* dst, uint32_t n) {
  for (uint32_t i = 0; i < n; i += 2) store32(dst + i, 0u);
}

inline void copy_q15(int16_t* dst, const int16_t* src, uint32_t n) {
  uint32_t i = 0;
  for (; i + 2 <= n; i += 2) store32(dst + i, load32(src + i));
  if (i < n) dst[i] = src[i];
}

// ---- requantisation ----

// Fused path of a ReLU layer (activation_min == output_zero_point z): q = sat8(z + rescale(max
// (acc, 0))), equal to clamp(z + rescale(acc), z, 127) because rescale is monotone with
// rescale(0) = 0 (z + rescale >= z >= -128, so the low side of the saturation never acts).
// Cortex-M4: BIC (max), LDRD (R), SMLAL, ASR, ADD, SSAT.
inline int8_t requantise_relu(int32_t acc, const CnnFusedRescale& f, int32_t z) {
  return static_cast<int8_t>(ssat8(z + cnn_rescale_fused_nonnegative(acc > 0 ? acc : 0, f)));
}

// Per output channel c < Cp: bias and fused constants (the dummy channel Cout, when Cout is odd,
// gets bias 0 and the last channel's constants; its outputs are never stored). Returns whether
// the whole layer takes the fused path: a ReLU at the output zero point and every multiplier
// fusable (cnn_rescale_fusable); otherwise the generic requantisation (cnn_kernels_s8_common.hpp).
bool prepare_requant(const int32_t* bias, uint32_t out_channels, uint32_t channels_padded,
                     const CnnRequantisation& rq, ConvChannelRequant* table) {
  bool fused = rq.activation_min == rq.output_zero_point;
  for (uint32_t o = 0; o < channels_padded; ++o) {
    const uint32_t c = o < out_channels ? o : out_channels - 1;
    table[o].bias = o < out_channels ? bias[o] : 0;
    if (cnn_rescale_fusable(rq.multiplier[c], rq.shift[c])) {
      table[o].rescale = cnn_fuse_rescale(rq.multiplier[c], rq.shift[c]);
    } else {
      table[o].rescale = CnnFusedRescale{0, 0, 0, 0};
      fused = false;
    }
  }
  return fused;
}

// ---- convolution ----

struct Acc2x2 {
  int32_t c0p0, c0p1, c1p0, c1p1;  // channel o / o+1, pixel 0 / 1
};

// Sums of a 2 x 2 block over kGroups groups of 4 taps: weights from w (channel o; channel o + 1
// kStrideW bytes further), activations from x (pixel 0; pixel 1 kStrideX bytes further); w
// advances past the taps. Fully unrolled asm steps, 12 instructions per 4 taps.
template <uint32_t kGroups, uint32_t kStrideW, uint32_t kStrideX>
inline void mac_2x2_run(const int16_t*& w, const int16_t* x, Acc2x2& a) {
#pragma GCC unroll 160
  for (uint32_t g = 0; g < kGroups; ++g) {
    mac_2x2_taps4<kStrideW, kStrideX>(w, x, a.c0p0, a.c0p1, a.c1p0, a.c1p1);
  }
}

// The same over kp taps with run-time sizes (any Cin): x1 = x0 + kp (im2col columns).
inline void mac_2x2_loop(const int16_t*& w, const int16_t* x0, uint32_t kp, Acc2x2& a) {
  const int16_t* const x1 = x0 + kp;
  for (uint32_t k = 0; k < kp; k += 4) {
    const Q15x4 v0 = load_q15x4(w + k);
    const Q15x4 v1 = load_q15x4(w + kp + k);
    const Q15x4 p0 = load_q15x4(x0 + k);
    const Q15x4 p1 = load_q15x4(x1 + k);
    a.c0p0 = smlad(v0.hi, p0.hi, smlad(v0.lo, p0.lo, a.c0p0));
    a.c0p1 = smlad(v0.hi, p1.hi, smlad(v0.lo, p1.lo, a.c0p1));
    a.c1p0 = smlad(v1.hi, p0.hi, smlad(v1.lo, p0.lo, a.c1p0));
    a.c1p1 = smlad(v1.hi, p1.hi, smlad(v1.lo, p1.lo, a.c1p1));
  }
  w += kp;
}

struct ConvCall {
  const int8_t* in;
  uint32_t height, width, in_channels, out_channels;
  int32_t input_zero_point;
  const CnnRequantisation* rq;
  const int16_t* weights;           // [Cp][Kp]
  const ConvChannelRequant* table;  // [Cp]
  int16_t* window;                  // [3][window_row]
  int16_t* columns;                 // [2][Kp]
  uint32_t taps_padded, window_row;
  int8_t* out;
};

// Requantises a 2 x 2 block (channels o, o + 1 of two pixels) and stores the outputs that exist.
// The generic path computes everything before the first store: int8 stores may alias any
// memory, so the compiler would otherwise reload the channel constants after each.
template <bool kFused>
inline void store_block(const Acc2x2& a, const ConvChannelRequant* t, uint32_t o,
                        const CnnRequantisation& rq, int32_t z, bool two_channels,
                        bool two_pixels, int8_t* d0, int8_t* d1) {
  if (kFused && two_channels && two_pixels) {
    requantise_relu_store_2x2<sizeof(ConvChannelRequant)>(a.c0p0, a.c0p1, a.c1p0, a.c1p1,
                                                          &t[0].rescale, z, d0 + o, d1 + o);
    return;
  }
  int8_t q00, q01, q10, q11;
  if (kFused) {
    q00 = requantise_relu(a.c0p0, t[0].rescale, z);
    q01 = requantise_relu(a.c0p1, t[0].rescale, z);
    q10 = requantise_relu(a.c1p0, t[1].rescale, z);
    q11 = requantise_relu(a.c1p1, t[1].rescale, z);
  } else {
    q00 = cnn_detail::requantise(a.c0p0, o, rq);
    q01 = two_pixels ? cnn_detail::requantise(a.c0p1, o, rq) : 0;
    q10 = two_channels ? cnn_detail::requantise(a.c1p0, o + 1, rq) : 0;
    q11 = two_channels && two_pixels ? cnn_detail::requantise(a.c1p1, o + 1, rq) : 0;
  }
  d0[o] = q00;
  if (two_pixels) d1[o] = q01;
  if (two_channels) {
    d0[o + 1] = q10;
    if (two_pixels) d1[o + 1] = q11;
  }
}

// The im2col column of output pixel x from the window: kernel row ky is the 3 * Cin q15
// starting at padded column x (image column x - 1) of window row ky.
inline void im2col(int16_t* const rows[3], uint32_t x, uint32_t cin, int16_t* col) {
  const uint32_t run = 3 * cin;
  for (uint32_t ky = 0; ky < 3; ++ky) copy_q15(col + ky * run, rows[ky] + x * cin, run);
}

// All channel pairs of one pixel pair: mac(w, a) adds channel o's and o + 1's sums (weights
// from w, advanced by kp) to a. d0: outputs of pixel x, d1 of pixel x + 1 (stored only when
// two_pixels).
template <bool kFused, typename Mac>
inline void conv_pixel_pair(const ConvCall& c, uint32_t kp, bool two_pixels, int8_t* d0,
                            int8_t* d1, Mac mac) {
  const int16_t* w = c.weights;
  const ConvChannelRequant* t = c.table;
  const CnnRequantisation& rq = *c.rq;
  const int32_t z = rq.output_zero_point;
  const uint32_t cout = c.out_channels;
  for (uint32_t o = 0; o < cout; o += 2, t += 2) {
    Acc2x2 a{t[0].bias, t[0].bias, t[1].bias, t[1].bias};
    mac(w, a);
    w += kp;  // past channel o + 1
    // An odd channel count pairs the last channel with the zero dummy channel Cout.
    store_block<kFused>(a, t, o, rq, z, o + 1 < cout, two_pixels, d0, d1);
  }
}

// kCin > 0: the input channel count fixed at compile time (Table I's 3 and 12; tap loops
// unrolled with immediate offsets). With kCin % 4 == 0 the pixel pairs read the window in
// place: kernel row ky of pixel x is 3 * kCin contiguous q15 (9 groups of 4 for 12) at padded
// column x of window row ky, pixel x + 1's is kCin further, and the weights of row ky follow
// row ky - 1's, so no im2col copy is needed. Otherwise (and for the odd last pixel of a row) the
// two im2col columns are copied out of the window first.
template <uint32_t kCin, bool kFused>
void conv_s8(const ConvCall& c) {
  constexpr uint32_t kGroups = kCin > 0 ? (9 * kCin + 3) / 4 : 0;
  constexpr uint32_t kColumnStride = 8 * kGroups;  // bytes between the rows / columns of a pair
  constexpr bool kInPlace = kCin > 0 && kCin % 4 == 0;
  static_assert(kColumnStride <= 1020, "mac_2x2_taps4 immediate offsets");
  const uint32_t cin = kCin > 0 ? kCin : c.in_channels;
  const uint32_t kp = kCin > 0 ? 4 * kGroups : c.taps_padded;
  const uint32_t h = c.height, w = c.width, cout = c.out_channels;
  const uint32_t row_elements = w * cin;
  const int32_t zero_point = c.input_zero_point;
  const int8_t* const in = c.in;
  int16_t* const col0 = c.columns;
  int16_t* const col1 = c.columns + kp;
  auto mac_columns = [&](const int16_t*& wp, Acc2x2& a) {
    if constexpr (kCin > 0) {
      mac_2x2_run<kGroups, kColumnStride, kColumnStride>(wp, col0, a);
    } else {
      mac_2x2_loop(wp, col0, kp, a);
    }
  };
  // rows[0..2]: input rows y - 1, y, y + 1, each after one zero pixel (zero rows outside).
  int16_t* rows[3] = {c.window, c.window + c.window_row, c.window + 2 * c.window_row};
  widen_s8(in, row_elements, zero_point, rows[1] + cin);
  if (h > 1) widen_s8(in + row_elements, row_elements, zero_point, rows[2] + cin);
  for (uint32_t y = 0; y < h; ++y) {
    if (y > 0) {
      int16_t* oldest = rows[0];
      rows[0] = rows[1];
      rows[1] = rows[2];
      rows[2] = oldest;
      if (y + 1 < h) {
        widen_s8(in + (y + 1) * row_elements, row_elements, zero_point, rows[2] + cin);
      } else {
        for (uint32_t i = 0; i < row_elements; ++i) rows[2][cin + i] = 0;  // below the image
      }
    }
    int8_t* out_row = c.out + y * w * cout;
    uint32_t x = 0;
    for (; x + 2 <= w; x += 2) {
      int8_t* d0 = out_row + x * cout;
      if constexpr (kInPlace) {
        const int16_t* r0 = rows[0] + x * cin;
        const int16_t* r1 = rows[1] + x * cin;
        const int16_t* r2 = rows[2] + x * cin;
        conv_pixel_pair<kFused>(c, kp, true, d0, d0 + cout, [&](const int16_t*& wp, Acc2x2& a) {
          constexpr uint32_t kRowGroups = 3 * kCin / 4;
          constexpr uint32_t kPixelStride = 2 * kCin;  // bytes from pixel x to x + 1
          mac_2x2_run<kRowGroups, kColumnStride, kPixelStride>(wp, r0, a);
          mac_2x2_run<kRowGroups, kColumnStride, kPixelStride>(wp, r1, a);
          mac_2x2_run<kRowGroups, kColumnStride, kPixelStride>(wp, r2, a);
        });
      } else {
        im2col(rows, x, cin, col0);
        im2col(rows, x + 1, cin, col1);
        conv_pixel_pair<kFused>(c, kp, true, d0, d0 + cout, mac_columns);
      }
    }
    if (x < w) {  // odd width: the last pixel alone (col1 keeps a stale column)
      im2col(rows, x, cin, col0);
      int8_t* d0 = out_row + x * cout;
      conv_pixel_pair<kFused>(c, kp, false, d0, d0 + cout, mac_columns);
    }
  }
}

template <bool kFused>
void conv_dispatch(const ConvCall& c) {
  switch (c.in_channels) {
    case 3:
      conv_s8<3, kFused>(c);
      break;
    case 12:
      conv_s8<12, kFused>(c);
      break;
    default:
      conv_s8<0, kFused>(c);
      break;
  }
}

// ---- fully connected ----

struct FcAcc {
  int32_t a0, a1, a2, a3;  // rows 0..kRows-1 (the others unused)
};

// Four terms of one FC row: acc + w[0..3] . x[0..3], the input already split into (x0, x2)
// and (x1, x3) by SXTB16; the weight word gets the same split. p advances by 4.
inline int32_t fc_mac4(const int8_t*& p, uint32_t x_even, uint32_t x_odd, int32_t acc) {
  const uint32_t wv = load32(p);
  p += 4;
  return smlad(sxtb16_ror8(wv), x_odd, smlad(sxtb16(wv), x_even, acc));
}

// a_r = bias[r] + sum_k w[r * n + k] * x[k], r < kRows, k < n. Per 4 k: one input LDR and two
// SXTB16 shared by the rows, per row one LDR, two SXTB16 and two SMLAD (weights read in place,
// any alignment); scalar tail for n % 4. The accumulators are named locals, never addressed:
// the int8 loads cannot alias them, so they stay in registers.
template <uint32_t kRows>
inline FcAcc fc_rows(const int8_t* x, const int8_t* w, uint32_t n, const int32_t* bias) {
  static_assert(kRows >= 1 && kRows <= 4, "1 to 4 rows");
  int32_t a0 = bias[0];
  int32_t a1 = kRows > 1 ? bias[1] : 0;
  int32_t a2 = kRows > 2 ? bias[2] : 0;
  int32_t a3 = kRows > 3 ? bias[3] : 0;
  const int8_t* p0 = w;
  const int8_t* p1 = w + (kRows > 1 ? n : 0);
  const int8_t* p2 = w + (kRows > 2 ? 2 * n : 0);
  const int8_t* p3 = w + (kRows > 3 ? 3 * n : 0);
  const int8_t* xp = x;
  const int8_t* const x_end4 = x + (n & ~3u);
  while (xp != x_end4) {
    const uint32_t xv = load32(xp);
    xp += 4;
    const uint32_t x_even = sxtb16(xv), x_odd = sxtb16_ror8(xv);
    a0 = fc_mac4(p0, x_even, x_odd, a0);
    if (kRows > 1) a1 = fc_mac4(p1, x_even, x_odd, a1);
    if (kRows > 2) a2 = fc_mac4(p2, x_even, x_odd, a2);
    if (kRows > 3) a3 = fc_mac4(p3, x_even, x_odd, a3);
  }
  for (uint32_t k = 0; k < (n & 3u); ++k) {
    const int32_t xk = xp[k];
    a0 += int32_t{p0[k]} * xk;
    if (kRows > 1) a1 += int32_t{p1[k]} * xk;
    if (kRows > 2) a2 += int32_t{p2[k]} * xk;
    if (kRows > 3) a3 += int32_t{p3[k]} * xk;
  }
  return FcAcc{a0, a1, a2, a3};
}

// Runs the FC dot products in blocks of 4, 2, 1 output rows; emit(o, acc) for each output.
template <uint32_t kRows, typename Emit>
inline void fc_block(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                     const int32_t* bias, uint32_t o, Emit& emit) {
  const FcAcc a = fc_rows<kRows>(in, weights_oi + static_cast<size_t>(o) * n_in, n_in, bias + o);
  emit(o, a.a0);
  if (kRows > 1) emit(o + 1, a.a1);
  if (kRows > 2) emit(o + 2, a.a2);
  if (kRows > 3) emit(o + 3, a.a3);
}

template <typename Emit>
void fc_s8(const int8_t* in, uint32_t n_in, const int8_t* weights_oi, const int32_t* bias,
           uint32_t n_out, Emit emit) {
  uint32_t o = 0;
  for (; o + 4 <= n_out; o += 4) fc_block<4>(in, n_in, weights_oi, bias, o, emit);
  if (o + 2 <= n_out) {
    fc_block<2>(in, n_in, weights_oi, bias, o, emit);
    o += 2;
  }
  if (o < n_out) fc_block<1>(in, n_in, weights_oi, bias, o, emit);
}

}  // namespace

void cnn_conv3x3_s8(const int8_t* in, uint32_t height, uint32_t width, uint32_t in_channels,
                    int32_t input_zero_point, const int8_t* weights_ohwi, const int32_t* bias,
                    uint32_t out_channels, const CnnRequantisation& requant, void* scratch,
                    int8_t* out) {
  if (height == 0 || width == 0) return;
  const ConvS8ScratchLayout l = cnn_detail::conv_s8_scratch_layout(width, in_channels,
                                                                   out_channels);
  uint8_t* base = static_cast<uint8_t*>(scratch);
  int16_t* weights = reinterpret_cast<int16_t*>(base + l.weights_offset);
  ConvChannelRequant* table = reinterpret_cast<ConvChannelRequant*>(base + l.requant_offset);
  int16_t* window = reinterpret_cast<int16_t*>(base + l.window_offset);
  int16_t* columns = reinterpret_cast<int16_t*>(base + l.columns_offset);
  // Per call (a few hundred to a few thousand instructions, against Cout * H * W * K MACs):
  // weights to q15 rows (widen_s8 with zero point 0), zero padding taps and the dummy channel.
  for (uint32_t o = 0; o < l.channels_padded; ++o) {
    int16_t* row = weights + o * l.taps_padded;
    uint32_t k = 0;
    if (o < out_channels) {
      widen_s8(weights_ohwi + o * l.taps, l.taps, 0, row);
      k = l.taps;
    }
    for (; k < l.taps_padded; ++k) row[k] = 0;
  }
  const bool fused = prepare_requant(bias, out_channels, l.channels_padded, requant, table);
  zero_q15(window, 3 * l.window_row);
  zero_q15(columns, 2 * l.taps_padded);
  const ConvCall c{in,     height,         width, in_channels, out_channels, input_zero_point,
                   &requant, weights,      table, window,      columns,      l.taps_padded,
                   l.window_row, out};
  if (fused) {
    conv_dispatch<true>(c);
  } else {
    conv_dispatch<false>(c);
  }
}

void cnn_maxpool2x2_s8(const int8_t* in, uint32_t height, uint32_t width, uint32_t channels,
                       int8_t* out) {
  // Four channels per word: SSUB8 + SEL is a byte-wise max; 4 LDR, 3 max, 1 STR per 4 outputs.
  cnn_detail::maxpool2x2_s8_windows(
      in, height, width, channels, out, [channels](const int8_t* a, const int8_t* b, int8_t* d) {
        const int8_t* const a_end4 = a + (channels & ~3u);
        while (a != a_end4) {
          const uint32_t top = max_s8x4(load32(a + channels), load32(a));
          const uint32_t bottom = max_s8x4(load32(b + channels), load32(b));
          store32(d, max_s8x4(top, bottom));
          a += 4;
          b += 4;
          d += 4;
        }
        cnn_detail::maxpool_window_s8(a, b, channels & 3u, channels, d);
      });
}

void cnn_fully_connected_s8(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                            const int32_t* bias, uint32_t n_out, const CnnRequantisation& requant,
                            int8_t* out) {
  const bool relu = requant.activation_min == requant.output_zero_point;
  fc_s8(in, n_in, weights_oi, bias, n_out, [&](uint32_t o, int32_t acc) {
    if (relu && cnn_rescale_fusable(requant.multiplier[o], requant.shift[o])) {
      out[o] = requantise_relu(acc, cnn_fuse_rescale(requant.multiplier[o], requant.shift[o]),
                               requant.output_zero_point);
    } else {
      out[o] = cnn_detail::requantise(acc, o, requant);
    }
  });
}

void cnn_fully_connected_s8_to_s16(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                                   const int32_t* bias, uint32_t n_out,
                                   const CnnRequantisation& requant, int16_t* out) {
  fc_s8(in, n_in, weights_oi, bias, n_out, [&](uint32_t o, int32_t acc) {
    out[o] = cnn_detail::requantise_s16(acc, o, requant);
  });
}

void cnn_fully_connected_s8_dequantise(const int8_t* in, uint32_t n_in, const int8_t* weights_oi,
                                       const int32_t* bias, uint32_t n_out,
                                       const float* output_scale, float* out) {
  fc_s8(in, n_in, weights_oi, bias, n_out, [&](uint32_t o, int32_t acc) {
    out[o] = output_scale[o] * static_cast<float>(acc);
  });
}

}  // namespace gpsplace
