#pragma once
// Deterministic random numbers for exploration noise: the same seed gives the same bits on
// x86-64 and on the Cortex-M4F.
//
// Integers: xoshiro128** 1.1 (Blackman & Vigna), 128-bit state, period 2^128 - 1, seeded per
// episode through splitmix64 (integer-only operations, identical on every target).
// Gaussians: the ziggurat method of Marsaglia & Tsang (2000) with 128 layers. One 32-bit draw
// gives the layer (low 7 bits) and a signed 25-bit abscissa (high 25 bits), so layer and value
// are independent bits. About 97.2 % of draws return after one integer compare and one float
// multiply; the rest use exp/log approximations built from +, -, *, / and bit operations only
// (no libm), so every path is IEEE-exact and reproducible. The tables are computed at compile
// time in double precision and rounded once to float.
#include <stdint.h>

namespace gpsplace {

struct Rng {
  uint32_t s[4];
};

// Seeds the generator for one episode (splitmix64 of `seed` fills the state; never all zero).
void rng_seed(Rng* rng, uint64_t seed);

inline uint32_t rng_rotl(uint32_t x, int k) { return (x << k) | (x >> (32 - k)); }

// Next 32 uniformly distributed bits.
inline uint32_t rng_next_u32(Rng* rng) {
  uint32_t* s = rng->s;
  const uint32_t result = rng_rotl(s[1] * 5u, 7) * 9u;
  const uint32_t t = s[1] << 9;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rng_rotl(s[3], 11);
  return result;
}

// Uniform in [0, 1) with 24 random bits (exactly representable in float).
inline float rng_uniform(Rng* rng) {
  return static_cast<float>(rng_next_u32(rng) >> 8) * (1.0f / 16777216.0f);
}

namespace detail {
constexpr int kZigguratLayers = 128;
struct ZigguratTables {
  uint32_t k[kZigguratLayers];  // accept |j| < k[i] at once (j the 25-bit signed abscissa)
  float w[kZigguratLayers];     // x = j * w[i]
  float f[kZigguratLayers];     // exp(-x_i^2 / 2) at the layer edges
  // The same acceptance test without |j|: bias[i] = k[i] - 1 (2^31 where k[i] = 0), and
  // |j| < k[i]  <=>  j + bias[i] <= 2 bias[i] in unsigned 32-bit arithmetic (for k >= 1 both
  // say j in [1 - k, k - 1]; for k = 0 the right side wraps to 0 and j + 2^31 > 0 for every
  // j in [-2^24, 2^24)). One add and one compare instead of abs, add and compare.
  uint32_t bias[kZigguratLayers];
};

// The fast-path test of layer `layer` for the signed abscissa j (see ZigguratTables::bias).
inline bool ziggurat_accepts(const ZigguratTables& t, int32_t j, uint32_t layer) {
  const uint32_t bias = t.bias[layer];
  return bias + static_cast<uint32_t>(j) <= (bias << 1);
}
extern const ZigguratTables kZiggurat;
// The rare path: wedge test and tail of layer 0 (needs more draws).
float rng_gaussian_slow(Rng* rng, int32_t j, uint32_t layer);
}  // namespace detail

// One standard normal draw, N(0, 1).
inline float rng_gaussian(Rng* rng) {
  const uint32_t bits = rng_next_u32(rng);
  const uint32_t layer = bits & 127u;
  const int32_t j = static_cast<int32_t>(bits) >> 7;  // arithmetic shift: [-2^24, 2^24)
  if (detail::ziggurat_accepts(detail::kZiggurat, j, layer)) {
    return static_cast<float>(j) * detail::kZiggurat.w[layer];
  }
  return detail::rng_gaussian_slow(rng, j, layer);
}

// n standard normal draws into out[0..n): the same values as n calls of rng_gaussian, with the
// generator state kept in registers on the fast path (the executor's noise vector).
inline void rng_gaussian_fill(Rng* rng, float* out, uint32_t n) {
  uint32_t s0 = rng->s[0], s1 = rng->s[1], s2 = rng->s[2], s3 = rng->s[3];
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t bits = rng_rotl(s1 * 5u, 7) * 9u;
    const uint32_t t = s1 << 9;
    s2 ^= s0;
    s3 ^= s1;
    s1 ^= s2;
    s0 ^= s3;
    s2 ^= t;
    s3 = rng_rotl(s3, 11);
    const uint32_t layer = bits & 127u;
    const int32_t j = static_cast<int32_t>(bits) >> 7;
    if (detail::ziggurat_accepts(detail::kZiggurat, j, layer)) {
      out[i] = static_cast<float>(j) * detail::kZiggurat.w[layer];
    } else {
      Rng spilled{{s0, s1, s2, s3}};
      out[i] = detail::rng_gaussian_slow(&spilled, j, layer);
      s0 = spilled.s[0];
      s1 = spilled.s[1];
      s2 = spilled.s[2];
      s3 = spilled.s[3];
    }
  }
  rng->s[0] = s0;
  rng->s[1] = s1;
  rng->s[2] = s2;
  rng->s[3] = s3;
}

// Reproducible exp and log in float from basic operations only (rel. error < 4e-7 on the
// ranges the ziggurat uses: exp on [-87, 0], log on (0, 1]). Exposed for tests.
float repro_exp(float x);
float repro_log(float x);

}  // namespace gpsplace
