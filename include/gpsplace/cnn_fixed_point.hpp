#pragma once
// Fixed-point requantisation of the int8 CNN (cnn_section.hpp): the one rounding rule used by
// every int8 layer, gemmlowp's
//   rescale(acc, M, shift) = RoundingDivideByPOT(SaturatingRoundingDoublingHighMul(acc, M), -shift)
// which computes acc * M * 2^(shift - 31) with
//   * SaturatingRoundingDoublingHighMul: (acc * M + 2^30) / 2^31 for acc*M >= 0 and
//     (acc * M + 1 - 2^30) / 2^31 otherwise, the division truncating toward zero, i.e.
//     acc * M / 2^31 rounded to nearest with ties toward +infinity (floor(v + 1/2));
//   * RoundingDivideByPOT: x / 2^e rounded to nearest, ties away from zero.
// The multiplier M is in [2^30, 2^31 - 1] and shift in [-31, 0] (real multipliers < 1), checked
// once by the section validator. Signed right shifts are arithmetic (GCC and Clang on every
// target this runtime supports).
#include <stdint.h>

namespace gpsplace {

inline int32_t cnn_saturating_rounding_doubling_high_mul(int32_t a, int32_t b) {
  if (a == b && a == INT32_MIN) return INT32_MAX;
  const int64_t ab = static_cast<int64_t>(a) * static_cast<int64_t>(b);
  const int64_t nudge = ab >= 0 ? (int64_t{1} << 30) : (int64_t{1} - (int64_t{1} << 30));
  const int64_t t = ab + nudge;
  // t / 2^31 truncated toward zero, without a 64-bit division (slow on the Cortex-M4).
  const int64_t q = t >= 0 ? (t >> 31) : -((-t) >> 31);
  return static_cast<int32_t>(q);
}

// exponent in [0, 31].
inline int32_t cnn_rounding_divide_by_pot(int32_t x, int32_t exponent) {
  const int32_t mask = static_cast<int32_t>((int64_t{1} << exponent) - 1);
  const int32_t remainder = x & mask;
  const int32_t threshold = (mask >> 1) + (x < 0 ? 1 : 0);
  return (x >> exponent) + (remainder > threshold ? 1 : 0);
}

// acc * multiplier * 2^(shift - 31), rounded as above; shift <= 0.
inline int32_t cnn_rescale(int32_t acc, int32_t multiplier, int32_t shift) {
  return cnn_rounding_divide_by_pot(cnn_saturating_rounding_doubling_high_mul(acc, multiplier),
                                    -shift);
}

// The same rescale in fused form, for kernels that requantise many outputs of one channel
// (cnn_kernels_s8_dsp.cpp): for multiplier M > 0 and e = -shift >= 1 the two rounding steps
// above fold into one 64-bit multiply-accumulate and one shift,
//   rescale(acc, M, shift) = floor((acc*M + R - s*2^31) / 2^(31+e)),   R = 2^30 + 2^(30+e),
// with s = 1 when acc < 0, else 0; the divisor is >= 2^32, so this is hi32(...) >> (e - 1).
// Proof: with M > 0 the high multiply is x = floor((acc*M + 2^30) / 2^31) (see above; no
// saturation); the divide by 2^e rounding ties away from zero is
// floor((x + 2^(e-1) - [x < 0]) / 2^e) (remainder > threshold above); for integers
// floor(v/a) + c = floor((v + c*a)/a) and floor(floor(v/a)/b) = floor(v/(a*b)) merge the two
// floors; and [x < 0] may be taken as [acc < 0]: they differ only when -2^30 <= acc*M < 0,
// where x = 0 and floor((2^(e-1) - s) / 2^e) = 0 either way. |acc*M + R| < 2^63: no overflow.
// Same rule, same bits (checked against cnn_rescale in tests/cnn); on the Cortex-M4 it is
// SMLAL + ASR for acc >= 0 (the ReLU layers clamp acc at 0 first: rescale is monotone and
// rescale(0) = 0, so the clamp does not change their output).
struct CnnFusedRescale {
  int32_t multiplier;  // M, > 0
  uint32_t round_lo;   // R mod 2^32
  int32_t round_hi;    // R / 2^32
  int32_t hi_shift;    // e - 1, in [0, 30]
};

inline bool cnn_rescale_fusable(int32_t multiplier, int32_t shift) {
  return multiplier > 0 && shift <= -1 && shift >= -31;
}

// Requires cnn_rescale_fusable(multiplier, shift).
inline CnnFusedRescale cnn_fuse_rescale(int32_t multiplier, int32_t shift) {
  const int32_t e = -shift;
  const uint64_t r = (uint64_t{1} << 30) + (uint64_t{1} << (30 + e));
  CnnFusedRescale f;
  f.multiplier = multiplier;
  f.round_lo = static_cast<uint32_t>(r);
  f.round_hi = static_cast<int32_t>(r >> 32);
  f.hi_shift = e - 1;
  return f;
}

inline int64_t cnn_fused_round(const CnnFusedRescale& f) {
  return static_cast<int64_t>(static_cast<uint64_t>(static_cast<uint32_t>(f.round_hi)) << 32 |
                              f.round_lo);
}

// rescale(acc, M, shift) for acc >= 0.
inline int32_t cnn_rescale_fused_nonnegative(int32_t acc, const CnnFusedRescale& f) {
  const int64_t u = static_cast<int64_t>(acc) * f.multiplier + cnn_fused_round(f);
  return static_cast<int32_t>(u >> 32) >> f.hi_shift;
}

// rescale(acc, M, shift) for any acc.
inline int32_t cnn_rescale_fused(int32_t acc, const CnnFusedRescale& f) {
  const int64_t sign = acc < 0 ? (int64_t{1} << 31) : 0;
  const int64_t u = static_cast<int64_t>(acc) * f.multiplier + cnn_fused_round(f) - sign;
  return static_cast<int32_t>(u >> 32) >> f.hi_shift;
}

// Round-half-away-from-zero of a float to an int32 clamped to [lo, hi], without libm and
// exactly (no `v + 0.5f` double rounding): NaN maps to lo.
inline int32_t cnn_round_clamp(float v, int32_t lo, int32_t hi) {
  if (!(v > static_cast<float>(lo))) return lo;  // also NaN
  if (!(v < static_cast<float>(hi))) return hi;
  const int32_t t = static_cast<int32_t>(v);  // truncates toward zero; |v| < 2^31 here
  const float frac = v - static_cast<float>(t);  // exact for |v| < 2^24; 0 above
  int32_t r = t;
  if (frac >= 0.5f) r = t + 1;
  if (frac <= -0.5f) r = t - 1;
  return r < lo ? lo : (r > hi ? hi : r);
}

}  // namespace gpsplace
