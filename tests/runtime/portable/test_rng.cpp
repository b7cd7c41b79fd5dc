// RNG: reference vectors, determinism, ziggurat tables, exp/log accuracy, normal moments.
#include <string.h>

#include "cases.hpp"
#include "check.hpp"
#include "gpsplace/rng.hpp"

namespace gpsplace::testing {

void rng_matches_reference_xoshiro128ss() {
  // Expected outputs from an independent implementation of splitmix64 seeding + xoshiro128**.
  struct Vector {
    uint64_t seed;
    uint32_t first[4];
    uint32_t thousandth;
  };
  const Vector vectors[] = {
      {0x0ull, {0xdec9045du, 0x9a089d75u, 0xab77d362u, 0xc3e16405u}, 0x8e49ce44u},
      {42ull, {0x69e85a2au, 0xf843fad0u, 0x0105185fu, 0x8a1f1ea6u}, 0x00f549f9u},
      {0x123456789abcdef0ull, {0x358e68efu, 0xb3d15e4eu, 0x4ece3ebbu, 0x6f696d1du}, 0x95e8d38fu},
  };
  for (const Vector& v : vectors) {
    Rng rng;
    rng_seed(&rng, v.seed);
    for (int i = 0; i < 4; ++i) GP_CHECK(rng_next_u32(&rng) == v.first[i]);
    for (int i = 4; i < 999; ++i) rng_next_u32(&rng);
    GP_CHECK(rng_next_u32(&rng) == v.thousandth);
  }
}

void rng_same_seed_same_stream() {
  Rng a, b, c;
  rng_seed(&a, 1234);
  rng_seed(&b, 1234);
  rng_seed(&c, 1235);
  uint32_t differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const float ga = rng_gaussian(&a), gb = rng_gaussian(&b), gc = rng_gaussian(&c);
    GP_CHECK(memcmp(&ga, &gb, sizeof ga) == 0);
    differ += memcmp(&ga, &gc, sizeof ga) != 0 ? 1u : 0u;
  }
  GP_CHECK(differ > 990);
  // The block form gives exactly the sequential draws, slow paths included.
  Rng d, e;
  rng_seed(&d, 99);
  rng_seed(&e, 99);
  for (int block = 0; block < 500; ++block) {
    float filled[7];
    rng_gaussian_fill(&d, filled, 7);
    for (int i = 0; i < 7; ++i) {
      const float single = rng_gaussian(&e);
      GP_CHECK(memcmp(&filled[i], &single, sizeof single) == 0);
    }
  }
  GP_CHECK(memcmp(d.s, e.s, sizeof d.s) == 0);
  for (int i = 0; i < 1000; ++i) {
    const float u = rng_uniform(&a);
    GP_CHECK(u >= 0.0f && u < 1.0f);
  }
}

void ziggurat_tables_are_consistent() {
  const detail::ZigguratTables& t = detail::kZiggurat;
  // Layer edges x_i = w_i 2^24 grow with i up to the tail start r; the density falls.
  for (int i = 1; i < 127; ++i) {
    GP_CHECK(t.w[i] < t.w[i + 1]);
    GP_CHECK(t.f[i] > t.f[i + 1]);
  }
  GP_CHECK(t.w[0] > t.w[127]);  // the base strip (rectangle + tail) is wider than r
  GP_CHECK(t.f[0] == 1.0f);
  // f_i = exp(-x_i^2/2) with x_i = w_i * 2^24; the edge of layer 127 is the tail start r.
  for (int i = 1; i < 128; ++i) {
    const float x = t.w[i] * 16777216.0f;
    GP_CHECK_NEAR(t.f[i], repro_exp(-0.5f * x * x), 2e-6);
  }
  GP_CHECK_NEAR(t.w[127] * 16777216.0, 3.442619855899, 1e-6);
  // Acceptance thresholds are ratios of neighbouring edges (< 2^24), and layer 1 never accepts.
  GP_CHECK(t.k[1] == 0);
  for (int i = 2; i < 128; ++i) GP_CHECK(t.k[i] > 0 && t.k[i] < 16777216u);
  // The bias form of the test is |j| < k exactly, at and around both edges of every layer.
  for (uint32_t i = 0; i < 128; ++i) {
    const int32_t k = static_cast<int32_t>(t.k[i]);
    const int32_t probes[] = {-16777216, -k - 1, -k, -k + 1, -1, 0, 1, k - 1, k, k + 1, 16777215};
    for (const int32_t j : probes) {
      if (j < -16777216 || j > 16777215) continue;
      const bool expected = static_cast<uint32_t>(j < 0 ? -j : j) < t.k[i];
      GP_CHECK(detail::ziggurat_accepts(t, j, i) == expected);
    }
  }
  double accept = 0;
  for (int i = 0; i < 128; ++i) accept += t.k[i] / 16777216.0;
  GP_CHECK(accept / 128 > 0.970 && accept / 128 < 0.975);  // 97.2 % of draws take the fast path
}

void repro_exp_and_log_are_accurate() {
  GP_CHECK(repro_exp(0.0f) == 1.0f);
  GP_CHECK(repro_log(1.0f) == 0.0f);
  GP_CHECK_NEAR(repro_exp(-0.69314718f), 0.5, 1e-7);
  GP_CHECK_NEAR(repro_exp(-1.0f), 0.36787944117, 2e-7);
  GP_CHECK_NEAR(repro_exp(-10.0f) / 4.539992976e-5, 1.0, 1e-6);
  GP_CHECK_NEAR(repro_log(0.5f), -0.69314718056, 2e-7);
  GP_CHECK_NEAR(repro_log(1.0f / 16777216.0f), -16.6355323334, 4e-6);
  GP_CHECK_NEAR(repro_log(0.1f), -2.302585093, 4e-7);
  // log(exp(x)) = x and exp(a + b) = exp(a) exp(b) on the ziggurat ranges.
  for (int i = 0; i <= 100; ++i) {
    const float x = -0.12f * static_cast<float>(i);
    GP_CHECK_NEAR(repro_log(repro_exp(x)), x, 2e-6 + 4e-7 * (-x));
    const float a = 0.5f * x, b = 0.5f * x;
    GP_CHECK_NEAR(repro_exp(a + b) / (repro_exp(a) * repro_exp(b)), 1.0, 1e-6);
  }
}

void gaussian_moments_match_standard_normal() {
  // 100000 draws: standard errors of the mean 0.0032, of the variance 0.0045, of the excess
  // kurtosis ~0.015; tolerances are 4-7 standard errors.
  Rng rng;
  rng_seed(&rng, 20240611);
  const int n = 100000;
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  int beyond1 = 0, beyond2 = 0, beyond_tail = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng_gaussian(&rng);
    s1 += z;
    s2 += z * z;
    s3 += z * z * z;
    s4 += z * z * z * z;
    const double a = z < 0 ? -z : z;
    beyond1 += a > 1.0;
    beyond2 += a > 2.0;
    beyond_tail += a > 3.442619855899;
  }
  const double mean = s1 / n, var = s2 / n - mean * mean;
  GP_CHECK_NEAR(mean, 0.0, 0.015);
  GP_CHECK_NEAR(var, 1.0, 0.02);
  GP_CHECK_NEAR(s3 / n, 0.0, 0.05);
  GP_CHECK_NEAR(s4 / n, 3.0, 0.1);
  GP_CHECK_NEAR(beyond1 / static_cast<double>(n), 0.317311, 0.006);  // 2(1 - Phi(1))
  GP_CHECK_NEAR(beyond2 / static_cast<double>(n), 0.045500, 0.003);  // 2(1 - Phi(2))
  GP_CHECK(beyond_tail >= 30 && beyond_tail <= 90);                  // expected 57.6
}

}  // namespace gpsplace::testing
