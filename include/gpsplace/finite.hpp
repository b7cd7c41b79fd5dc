#pragma once
// Finiteness by the bit pattern: a float is finite when its exponent is not all ones (that
// pattern encodes Inf and NaN). A bit test rather than isfinite(), so that the answer does not
// depend on the compiler's floating-point flags and costs one AND and one compare on the target.
#include <stdint.h>
#include <string.h>

namespace gpsplace {

inline bool finite_bits(float value) {
  uint32_t bits;
  memcpy(&bits, &value, sizeof bits);
  return (bits & 0x7f800000u) != 0x7f800000u;
}

// Index of the first non-finite of n floats, or n when all are finite.
inline uint32_t first_non_finite(const float* values, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    if (!finite_bits(values[i])) return i;
  }
  return n;
}

inline bool all_finite(const float* values, uint32_t n) { return first_non_finite(values, n) == n; }

}  // namespace gpsplace
