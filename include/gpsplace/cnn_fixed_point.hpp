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
