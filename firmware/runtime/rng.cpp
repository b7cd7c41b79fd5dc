// Seeding, ziggurat tables and the rare ziggurat paths (rng.hpp).
#include "gpsplace/rng.hpp"

#include <string.h>

namespace gpsplace {
namespace {

// ---- Compile-time double-precision helpers for the tables (evaluated by the compiler with
// exact IEEE arithmetic, hence the same on every target). Series lengths are chosen so that
// the truncation error is far below double rounding on the arguments used (|x| <= 6).

constexpr double kLn2 = 0.69314718055994530942;

constexpr double const_exp(double x) {
  // exp(x) = 2^k exp(r), r = x - k ln2, |r| <= ln2/2; Taylor series of exp(r).
  int k = static_cast<int>(x / kLn2 + (x < 0 ? -0.5 : 0.5));
  const double r = x - k * kLn2;
  double term = 1.0, sum = 1.0;
  for (int i = 1; i < 30; ++i) {
    term *= r / i;
    sum += term;
  }
  for (; k > 0; --k) sum *= 2.0;
  for (; k < 0; ++k) sum *= 0.5;
  return sum;
}

constexpr double const_log(double x) {
  // x = m 2^e with m in [0.75, 1.5); log m = 2 atanh(s), s = (m - 1)/(m + 1), |s| < 0.2.
  int e = 0;
  while (x >= 1.5) { x *= 0.5; ++e; }
  while (x < 0.75) { x *= 2.0; --e; }
  const double s = (x - 1.0) / (x + 1.0), s2 = s * s;
  double power = s, sum = 0.0;
  for (int i = 0; i < 40; ++i) {
    sum += power / (2 * i + 1);
    power *= s2;
  }
  return 2.0 * sum + e * kLn2;
}

constexpr double const_sqrt(double x) {
  double y = x > 1.0 ? x : 1.0;
  for (int i = 0; i < 80; ++i) y = 0.5 * (y + x / y);
  return y;
}

// Marsaglia & Tsang (2000), 128 layers: r is the start of the tail, v the area of each layer.
constexpr double kR = 3.442619855899;
constexpr double kV = 9.91256303526217e-3;
constexpr double kScale = 16777216.0;  // 2^24: the abscissa j has 24 magnitude bits

constexpr detail::ZigguratTables make_ziggurat_tables() {
  detail::ZigguratTables t{};
  double dn = kR, tn = kR;
  const double q = kV / const_exp(-0.5 * dn * dn);
  t.k[0] = static_cast<uint32_t>((dn / q) * kScale);
  t.k[1] = 0;
  t.w[0] = static_cast<float>(q / kScale);
  t.w[127] = static_cast<float>(dn / kScale);
  t.f[0] = 1.0f;
  t.f[127] = static_cast<float>(const_exp(-0.5 * dn * dn));
  for (int i = 126; i >= 1; --i) {
    dn = const_sqrt(-2.0 * const_log(kV / dn + const_exp(-0.5 * dn * dn)));
    t.k[i + 1] = static_cast<uint32_t>((dn / tn) * kScale);
    tn = dn;
    t.f[i] = static_cast<float>(const_exp(-0.5 * dn * dn));
    t.w[i] = static_cast<float>(dn / kScale);
  }
  for (int i = 0; i < detail::kZigguratLayers; ++i) {
    t.bias[i] = t.k[i] == 0 ? 0x80000000u : t.k[i] - 1;
  }
  return t;
}

uint64_t splitmix64(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

float bits_to_float(uint32_t bits) {
  float f;
  memcpy(&f, &bits, sizeof f);
  return f;
}

uint32_t float_to_bits(float f) {
  uint32_t bits;
  memcpy(&bits, &f, sizeof bits);
  return bits;
}

// Uniform in (0, 1]: never 0, so that its log is finite.
float uniform_open0(Rng* rng) {
  return static_cast<float>((rng_next_u32(rng) >> 8) + 1u) * (1.0f / 16777216.0f);
}

}  // namespace

namespace detail {
constexpr ZigguratTables kZiggurat = make_ziggurat_tables();
}  // namespace detail

void rng_seed(Rng* rng, uint64_t seed) {
  uint64_t state = seed;
  const uint64_t a = splitmix64(&state), b = splitmix64(&state);
  rng->s[0] = static_cast<uint32_t>(a);
  rng->s[1] = static_cast<uint32_t>(a >> 32);
  rng->s[2] = static_cast<uint32_t>(b);
  rng->s[3] = static_cast<uint32_t>(b >> 32);
  if ((rng->s[0] | rng->s[1] | rng->s[2] | rng->s[3]) == 0) rng->s[0] = 1;  // the one bad state
}

float repro_exp(float x) {
  // exp(x) = 2^n exp(r), n = round(x / ln2), r = x - n ln2 with ln2 split in a high part
  // exact in float (Cody & Waite) so that n*ln2_hi is exact; degree-7 Taylor on |r| <= 0.35.
  if (x < -87.0f) x = -87.0f;
  if (x > 88.0f) x = 88.0f;
  const float t = x * 1.44269504f;
  const int n = static_cast<int>(t < 0.0f ? t - 0.5f : t + 0.5f);
  const float nf = static_cast<float>(n);
  const float r = (x - nf * 0.693145752f) - nf * 1.42860677e-6f;
  float p = 1.0f / 5040.0f;
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  return p * bits_to_float(static_cast<uint32_t>(n + 127) << 23);
}

float repro_log(float x) {
  // x = m 2^e with m in [sqrt(1/2), sqrt(2)); log m = 2 atanh(s), s = (m-1)/(m+1), |s| < 0.172,
  // series to s^11. Normal positive x only (the ziggurat passes (0, 1] with 24-bit steps).
  const uint32_t bits = float_to_bits(x);
  int e = static_cast<int>((bits >> 23) & 0xffu) - 127;
  float m = bits_to_float((bits & 0x007fffffu) | 0x3f800000u);
  if (m > 1.41421356f) {
    m = m * 0.5f;
    e += 1;
  }
  const float s = (m - 1.0f) / (m + 1.0f);
  const float s2 = s * s;
  float p = 1.0f / 11.0f;
  p = p * s2 + 1.0f / 9.0f;
  p = p * s2 + 1.0f / 7.0f;
  p = p * s2 + 1.0f / 5.0f;
  p = p * s2 + 1.0f / 3.0f;
  p = p * s2 + 1.0f;
  const float ef = static_cast<float>(e);
  return (ef * 0.693145752f + ef * 1.42860677e-6f) + 2.0f * s * p;
}

namespace detail {

float rng_gaussian_slow(Rng* rng, int32_t j, uint32_t layer) {
  constexpr float kTail = static_cast<float>(kR);
  constexpr float kInvTail = static_cast<float>(1.0 / kR);
  for (;;) {
    const float x = static_cast<float>(j) * kZiggurat.w[layer];
    if (layer == 0) {
      // Tail beyond r (Marsaglia 1964): x = -log(u1)/r, y = -log(u2), accept if 2y >= x^2.
      float tx, ty;
      do {
        tx = -repro_log(uniform_open0(rng)) * kInvTail;
        ty = -repro_log(uniform_open0(rng));
      } while (ty + ty < tx * tx);
      return j > 0 ? kTail + tx : -kTail - tx;
    }
    // Wedge between the layer's rectangle and the density.
    const float f_hi = kZiggurat.f[layer - 1], f_lo = kZiggurat.f[layer];
    if (f_lo + rng_uniform(rng) * (f_hi - f_lo) < repro_exp(-0.5f * x * x)) return x;
    const uint32_t bits = rng_next_u32(rng);
    layer = bits & 127u;
    j = static_cast<int32_t>(bits) >> 7;
    if (ziggurat_accepts(kZiggurat, j, layer)) return static_cast<float>(j) * kZiggurat.w[layer];
  }
}

}  // namespace detail
}  // namespace gpsplace
