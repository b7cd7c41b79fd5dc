// Every runtime CNN kernel alone against a naive reference written here, plus the fixed-point
// requantisation against the host integer reference's independent formulation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "cnn/cnn_int8_reference.hpp"
#include "cnn_test_util.hpp"
#include "gpsplace/cnn_fixed_point.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace::cnn::test {
namespace {

std::vector<int8_t> random_s8(size_t n, int lo, int hi, std::mt19937_64* rng) {
  std::uniform_int_distribution<int> u(lo, hi);
  std::vector<int8_t> v(n);
  for (int8_t& x : v) x = static_cast<int8_t>(u(*rng));
  return v;
}

// Naive HWC conv in double, HWIO weights.
std::vector<double> naive_conv_f32(const std::vector<float>& in, uint32_t h, uint32_t w,
                                   uint32_t ci, const std::vector<float>& wt,
                                   const std::vector<float>& b, uint32_t co, bool relu) {
  std::vector<double> out(static_cast<size_t>(h) * w * co);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x)
      for (uint32_t o = 0; o < co; ++o) {
        double acc = b[o];
        for (int ky = 0; ky < 3; ++ky)
          for (int kx = 0; kx < 3; ++kx) {
            const int yy = int(y) + ky - 1, xx = int(x) + kx - 1;
            if (yy < 0 || xx < 0 || yy >= int(h) || xx >= int(w)) continue;
            for (uint32_t i = 0; i < ci; ++i)
              acc += double(wt[((ky * 3 + kx) * ci + i) * co + o]) * in[(yy * w + xx) * ci + i];
          }
        out[(y * w + x) * co + o] = relu ? std::max(acc, 0.0) : acc;
      }
  return out;
}

class ConvF32 : public ::testing::TestWithParam<uint32_t> {};

TEST_P(ConvF32, MatchesNaiveReferenceIncludingBorders) {
  const uint32_t co = GetParam();
  const uint32_t h = 7, w = 9, ci = 3;
  std::mt19937_64 rng(co);
  const std::vector<float> in = random_vector(h * w * ci, 1.0f, &rng);
  const std::vector<float> wt = random_vector(9 * ci * co, 0.5f, &rng);
  const std::vector<float> b = random_vector(co, 0.5f, &rng);
  for (bool relu : {false, true}) {
    std::vector<float> out(h * w * co, -1.0f);
    cnn_conv3x3_f32(in.data(), h, w, ci, wt.data(), b.data(), co, relu, out.data());
    const std::vector<double> ref = naive_conv_f32(in, h, w, ci, wt, b, co, relu);
    size_t negatives = 0;
    for (size_t k = 0; k < out.size(); ++k) {
      EXPECT_NEAR(out[k], ref[k], 1e-5) << "k=" << k << " relu=" << relu;
      negatives += out[k] < 0.0f;
    }
    if (relu) {
      EXPECT_EQ(negatives, 0u);
    } else {
      EXPECT_GT(negatives, 0u);  // the data exercise the ReLU
    }
  }
}

// 12 and 10 take the specialised paths, 5 the generic one.
INSTANTIATE_TEST_SUITE_P(Channels, ConvF32, ::testing::Values(5u, 10u, 12u));

TEST(CnnKernels, MaxPoolF32FloorsOddSizes) {
  const uint32_t h = 5, w = 7, c = 3;
  std::mt19937_64 rng(3);
  const std::vector<float> in = random_vector(h * w * c, 1.0f, &rng);
  std::vector<float> out((h / 2) * (w / 2) * c);
  cnn_maxpool2x2_f32(in.data(), h, w, c, out.data());
  for (uint32_t y = 0; y < h / 2; ++y)
    for (uint32_t x = 0; x < w / 2; ++x)
      for (uint32_t k = 0; k < c; ++k) {
        float m = -std::numeric_limits<float>::infinity();
        for (uint32_t dy = 0; dy < 2; ++dy)
          for (uint32_t dx = 0; dx < 2; ++dx)
            m = std::max(m, in[((2 * y + dy) * w + 2 * x + dx) * c + k]);
        EXPECT_EQ(out[(y * (w / 2) + x) * c + k], m);
      }
}

TEST(CnnKernels, FullyConnectedF32MatchesNaiveAndSkipsZerosExactly) {
  const uint32_t n_in = 37, n_out = 11;
  std::mt19937_64 rng(4);
  std::vector<float> in = random_vector(n_in, 1.0f, &rng);
  for (uint32_t i = 0; i < n_in; i += 3) in[i] = 0.0f;
  const std::vector<float> wt = random_vector(n_in * n_out, 1.0f, &rng);  // input-major
  const std::vector<float> b = random_vector(n_out, 1.0f, &rng);
  std::vector<float> out(n_out);
  cnn_fully_connected_f32(in.data(), n_in, wt.data(), b.data(), n_out, false, out.data());
  for (uint32_t o = 0; o < n_out; ++o) {
    float acc = b[o];  // same order, float: bit-identical
    for (uint32_t i = 0; i < n_in; ++i) acc = acc + in[i] * wt[i * n_out + o];
    EXPECT_EQ(out[o], acc);
  }
}

TEST(CnnKernels, ReluF32AndS8) {
  std::vector<float> f{-2.0f, -0.0f, 0.0f, 1.5f, -1e-30f, 3.0f};
  cnn_relu_f32(f.data(), static_cast<uint32_t>(f.size()));
  const std::vector<float> expect_f{0.0f, 0.0f, 0.0f, 1.5f, 0.0f, 3.0f};
  EXPECT_EQ(f, expect_f);
  std::vector<int8_t> q{-128, -20, -19, -18, 0, 127};
  cnn_relu_s8(q.data(), static_cast<uint32_t>(q.size()), -19);
  const std::vector<int8_t> expect_q{-19, -19, -19, -18, 0, 127};
  EXPECT_EQ(q, expect_q);
}

int8_t naive_requantise(int64_t acc, int32_t m, int32_t s, int32_t z, int32_t lo) {
  const int64_t r = int64_t{z} + reference_rescale(static_cast<int32_t>(acc), m, s);
  return static_cast<int8_t>(std::clamp<int64_t>(r, lo, 127));
}

TEST(CnnKernels, ConvS8MatchesNaiveReference) {
  const uint32_t h = 6, w = 5, ci = 4, co = 7;
  std::mt19937_64 rng(5);
  const std::vector<int8_t> in = random_s8(h * w * ci, -128, 127, &rng);
  const std::vector<int8_t> wt = random_s8(co * 9 * ci, -127, 127, &rng);  // OHWI
  std::vector<int32_t> bias(co), mult(co), shift(co);
  std::uniform_int_distribution<int32_t> ub(-5000, 5000), um(1 << 30, INT32_MAX), us(-12, -6);
  for (uint32_t o = 0; o < co; ++o) {
    bias[o] = ub(rng);
    mult[o] = um(rng);
    shift[o] = us(rng);
  }
  const int32_t z_in = 17, z_out = -40;
  for (int32_t lo : {-128, z_out}) {
    const CnnRequantisation rq{mult.data(), shift.data(), z_out, lo};
    std::vector<int8_t> out(h * w * co);
    std::vector<uint64_t> scratch(cnn_conv3x3_s8_scratch_bytes(w, ci, co) / 8 + 1);
    cnn_conv3x3_s8(in.data(), h, w, ci, z_in, wt.data(), bias.data(), co, rq, scratch.data(),
                   out.data());
    size_t clamped_low = 0;
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x)
        for (uint32_t o = 0; o < co; ++o) {
          int64_t acc = bias[o];
          for (int ky = 0; ky < 3; ++ky)
            for (int kx = 0; kx < 3; ++kx) {
              const int yy = int(y) + ky - 1, xx = int(x) + kx - 1;
              if (yy < 0 || xx < 0 || yy >= int(h) || xx >= int(w)) continue;
              for (uint32_t i = 0; i < ci; ++i)
                acc += int64_t{wt[((o * 3 + ky) * 3 + kx) * ci + i]} *
                       (in[(yy * w + xx) * ci + i] - z_in);
            }
          const int8_t expect = naive_requantise(acc, mult[o], shift[o], z_out, lo);
          EXPECT_EQ(out[(y * w + x) * co + o], expect);
          clamped_low += expect == lo;
        }
    EXPECT_GT(clamped_low, 0u);  // the clamp is exercised
  }
}

TEST(CnnKernels, MaxPoolS8) {
  const uint32_t h = 4, w = 6, c = 2;
  std::mt19937_64 rng(6);
  const std::vector<int8_t> in = random_s8(h * w * c, -128, 127, &rng);
  std::vector<int8_t> out((h / 2) * (w / 2) * c);
  cnn_maxpool2x2_s8(in.data(), h, w, c, out.data());
  for (uint32_t y = 0; y < h / 2; ++y)
    for (uint32_t x = 0; x < w / 2; ++x)
      for (uint32_t k = 0; k < c; ++k) {
        const int8_t m = std::max({in[((2 * y) * w + 2 * x) * c + k], in[((2 * y) * w + 2 * x + 1) * c + k],
                                   in[((2 * y + 1) * w + 2 * x) * c + k],
                                   in[((2 * y + 1) * w + 2 * x + 1) * c + k]});
        EXPECT_EQ(out[(y * (w / 2) + x) * c + k], m);
      }
}

TEST(CnnKernels, FullyConnectedS8AndDequantise) {
  const uint32_t n_in = 301, n_out = 9;
  std::mt19937_64 rng(7);
  const std::vector<int8_t> in = random_s8(n_in, -128, 127, &rng);
  const std::vector<int8_t> wt = random_s8(n_in * n_out, -127, 127, &rng);  // output-major
  std::vector<int32_t> bias(n_out), mult(n_out, 1518500250), shift(n_out, -14);
  std::vector<float> scale(n_out);
  for (uint32_t o = 0; o < n_out; ++o) {
    bias[o] = static_cast<int32_t>(o) * 1000 - 4000;
    scale[o] = 1e-4f * (o + 1);
  }
  const CnnRequantisation rq{mult.data(), shift.data(), 3, -128};
  std::vector<int8_t> out(n_out);
  std::vector<float> outf(n_out);
  cnn_fully_connected_s8(in.data(), n_in, wt.data(), bias.data(), n_out, rq, out.data());
  cnn_fully_connected_s8_dequantise(in.data(), n_in, wt.data(), bias.data(), n_out, scale.data(),
                                    outf.data());
  for (uint32_t o = 0; o < n_out; ++o) {
    int64_t acc = bias[o];
    for (uint32_t i = 0; i < n_in; ++i) acc += int64_t{wt[o * n_in + i]} * in[i];
    EXPECT_EQ(out[o], naive_requantise(acc, mult[o], shift[o], 3, -128));
    EXPECT_EQ(outf[o], scale[o] * static_cast<float>(acc));
  }
}

// The 16-bit head's kernels (kCnnFormatInt8Head16): int16 (or int8) inputs against int8 weights,
// the int8 rule's requantisation clamped to [lo, 32767], and the dequantising FC3.
TEST(CnnKernels, FullyConnectedS16AndS8ToS16AndDequantise) {
  const uint32_t n_in = 57, n_out = 9;
  std::mt19937_64 rng(17);
  std::uniform_int_distribution<int> wide(-32768, 32767);
  std::vector<int16_t> in16(n_in);
  for (int16_t& x : in16) x = static_cast<int16_t>(wide(rng));
  const std::vector<int8_t> in8 = random_s8(n_in, -128, 127, &rng);
  const std::vector<int8_t> wt = random_s8(n_in * n_out, -127, 127, &rng);  // output-major
  std::vector<int32_t> bias(n_out), mult(n_out, 1518500250), shift(n_out, -6);
  std::vector<float> scale(n_out);
  for (uint32_t o = 0; o < n_out; ++o) {
    bias[o] = static_cast<int32_t>(o) * 100000 - 400000;
    scale[o] = 1e-6f * (o + 1);
  }
  const CnnRequantisation relu{mult.data(), shift.data(), 0, 0};
  std::vector<int16_t> out16(n_out), out8to16(n_out);
  std::vector<float> outf(n_out);
  cnn_fully_connected_s16(in16.data(), n_in, wt.data(), bias.data(), n_out, relu, out16.data());
  cnn_fully_connected_s8_to_s16(in8.data(), n_in, wt.data(), bias.data(), n_out, relu, out8to16.data());
  cnn_fully_connected_s16_dequantise(in16.data(), n_in, wt.data(), bias.data(), n_out, scale.data(),
                                     outf.data());
  bool clamped_high = false, clamped_low = false;
  for (uint32_t o = 0; o < n_out; ++o) {
    int64_t acc16 = bias[o], acc8 = bias[o];
    for (uint32_t i = 0; i < n_in; ++i) {
      acc16 += int64_t{wt[o * n_in + i]} * in16[i];
      acc8 += int64_t{wt[o * n_in + i]} * in8[i];
    }
    const int64_t r16 = reference_rescale(static_cast<int32_t>(acc16), mult[o], shift[o]);
    EXPECT_EQ(out16[o], std::clamp<int64_t>(r16, 0, 32767)) << o;
    clamped_high = clamped_high || r16 > 32767;
    clamped_low = clamped_low || r16 < 0;
    EXPECT_EQ(out8to16[o],
              std::clamp<int64_t>(reference_rescale(static_cast<int32_t>(acc8), mult[o], shift[o]), 0, 32767));
    EXPECT_EQ(outf[o], scale[o] * static_cast<float>(acc16));
  }
  EXPECT_TRUE(clamped_high && clamped_low);  // both ends of the clamp were exercised
}

// The int16 soft-argmax is the int8 one's float coordinates quantised at 16 bits: both round the
// same quotient f, so their dequantised outputs are within half a step of each other's scale.
TEST(CnnKernels, SoftArgmaxS8ToS16IsTheInt8CoordinatesAtSixteenBits) {
  std::mt19937_64 rng(16);
  std::vector<uint32_t> table(kCnnSoftArgmaxTableSize);
  for (uint32_t d = 0; d < table.size(); ++d) {
    table[d] = static_cast<uint32_t>(std::llround(std::ldexp(std::exp(-0.05 * d), 24)));
  }
  const uint32_t h = 10, w = 9, c = 5;
  const std::vector<int8_t> in = random_s8(size_t{h} * w * c, -128, 127, &rng);
  const float scale8 = 2.0f / 255.0f, scale16 = 1.0f / 32767.0f;
  std::vector<int8_t> out8(2 * c);
  std::vector<int16_t> out16(2 * c);
  cnn_soft_argmax_s8(in.data(), h, w, c, table.data(), scale8, 0, out8.data());
  cnn_soft_argmax_s8_to_s16(in.data(), h, w, c, table.data(), scale16, out16.data());
  for (uint32_t k = 0; k < 2 * c; ++k) {
    // Both quantise the same float f: |q8 s8 - f| <= s8 / 2 and |q16 s16 - f| <= s16 / 2.
    EXPECT_LE(std::fabs(out16[k] * scale16 - out8[k] * scale8), 0.5 * (scale8 + scale16) + 1e-7) << k;
  }
}

TEST(CnnKernels, ExpNonPositiveIsWithinTwoUlpOfLibm) {
  double worst = 0.0;
  for (int i = 0; i <= 800000; ++i) {
    const float x = -80.0f * static_cast<float>(i) / 800000.0f;
    const double want = std::exp(static_cast<double>(x));
    const double got = cnn_exp_nonpositive_f32(x);
    worst = std::max(worst, std::fabs(got - want) / want);
  }
  EXPECT_LE(worst, 2.0 * 5.97e-8);  // 2 ulp of float at 1
  EXPECT_EQ(cnn_exp_nonpositive_f32(0.0f), 1.0f);
  EXPECT_EQ(cnn_exp_nonpositive_f32(-80.5f), 0.0f);
  EXPECT_EQ(cnn_exp_nonpositive_f32(std::numeric_limits<float>::quiet_NaN()), 0.0f);
  EXPECT_EQ(cnn_exp_nonpositive_f32(-std::numeric_limits<float>::infinity()), 0.0f);
}

// Soft-argmax in double over an HWC map: per channel (x, y) expected coordinates in [-1, 1].
std::vector<double> naive_soft_argmax(const std::vector<float>& in, uint32_t h, uint32_t w, uint32_t c,
                                      double gain) {
  std::vector<double> out(2 * c);
  for (uint32_t k = 0; k < c; ++k) {
    double peak = -1e300, s = 0, sx = 0, sy = 0;
    for (uint32_t p = 0; p < h * w; ++p) peak = std::max(peak, double(in[p * c + k]));
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        const double e = std::exp(gain * (in[(y * w + x) * c + k] - peak));
        s += e;
        sx += e * (-1.0 + 2.0 * x / (w - 1));
        sy += e * (-1.0 + 2.0 * y / (h - 1));
      }
    out[2 * k] = sx / s;
    out[2 * k + 1] = sy / s;
  }
  return out;
}

TEST(CnnKernels, SoftArgmaxF32MatchesDoubleReferenceAndFindsAPeak) {
  std::mt19937_64 rng(5);
  for (const uint32_t side : {2u, 7u, 32u, 100u}) {
    const uint32_t h = side, w = side + 3, c = 10;
    const std::vector<float> in = random_vector(size_t{h} * w * c, 2.0f, &rng);
    std::vector<float> out(2 * c);
    for (const float gain : {0.5f, 4.0f, 40.0f}) {
      cnn_soft_argmax_f32(in.data(), h, w, c, gain, out.data());
      const std::vector<double> want = naive_soft_argmax(in, h, w, c, gain);
      for (uint32_t k = 0; k < 2 * c; ++k) EXPECT_NEAR(out[k], want[k], 2e-6) << side << " " << gain << " " << k;
    }
  }
  // One bright pixel at (y, x) = (3, 5) of a 6 x 9 map: a sharp softmax puts channel 0 there;
  // a flat channel 1 sits at the centre.
  std::vector<float> in(6 * 9 * 2, 0.0f);
  in[(3 * 9 + 5) * 2] = 10.0f;
  float out[4];
  cnn_soft_argmax_f32(in.data(), 6, 9, 2, 5.0f, out);
  EXPECT_NEAR(out[0], -1.0 + 2.0 * 5 / 8, 1e-6);
  EXPECT_NEAR(out[1], -1.0 + 2.0 * 3 / 5, 1e-6);
  EXPECT_EQ(out[2], 0.0f);
  EXPECT_EQ(out[3], 0.0f);
}

TEST(CnnKernels, SoftArgmaxS8MatchesExactRationalReference) {
  std::mt19937_64 rng(6);
  std::vector<uint32_t> table(kCnnSoftArgmaxTableSize);
  for (uint32_t d = 0; d < table.size(); ++d) {
    table[d] = static_cast<uint32_t>(std::llround(std::ldexp(std::exp(-0.05 * d), 24)));
  }
  for (const uint32_t side : {2u, 9u, 50u}) {
    const uint32_t h = side + 1, w = side, c = 7;
    const std::vector<int8_t> in = random_s8(size_t{h} * w * c, -128, 127, &rng);
    std::vector<int8_t> out(2 * c);
    const float scale = 2.0f / 255.0f;
    const int32_t zero = -3;
    cnn_soft_argmax_s8(in.data(), h, w, c, table.data(), scale, zero, out.data());
    for (uint32_t k = 0; k < c; ++k) {
      int peak = -128;
      for (uint32_t p = 0; p < h * w; ++p) peak = std::max(peak, int(in[p * c + k]));
      long double s = 0, sx = 0, sy = 0;
      for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
          const long double e = table[peak - in[(y * w + x) * c + k]];
          s += e;
          sx += e * (2.0L * x - (w - 1));
          sy += e * (2.0L * y - (h - 1));
        }
      // The kernel's one float division may round the quotient differently from the exact
      // one: allow one step where the exact value lies within 1e-4 steps of a rounding tie.
      const long double exact[2] = {sx / (s * (w - 1)) / scale, sy / (s * (h - 1)) / scale};
      for (int i = 0; i < 2; ++i) {
        const long double v = exact[i];
        const long double want = std::clamp(std::round(v) + zero, -128.0L, 127.0L);
        const bool near_tie = std::fabs(std::fabs(v - std::trunc(v)) - 0.5L) < 1e-4L;
        EXPECT_LE(std::fabs(static_cast<long double>(out[2 * k + i]) - want), near_tie ? 1.0L : 0.0L)
            << side << " channel " << k << " coordinate " << i;
      }
    }
  }
}

TEST(CnnFixedPoint, RescaleMatchesIndependentReferenceAndExactRational) {
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<int32_t> ua(INT32_MIN + 1, INT32_MAX), um(1 << 30, INT32_MAX),
      us(-31, 0);
  for (int k = 0; k < 200000; ++k) {
    const int32_t a = k < 100000 ? ua(rng) : ua(rng) % 100000;
    const int32_t m = um(rng), s = us(rng);
    ASSERT_EQ(cnn_rescale(a, m, s), reference_rescale(a, m, s)) << a << " " << m << " " << s;
  }
  // Ties: acc*M/2^31 = +-0.5 exactly rounds toward +inf in step 1; step 2 rounds ties away.
  EXPECT_EQ(cnn_rescale(1, 1 << 30, 0), 1);
  EXPECT_EQ(cnn_rescale(-1, 1 << 30, 0), 0);
  EXPECT_EQ(cnn_rescale(6, 1 << 30, -2), 1);    // 3 / 4 -> 1
  EXPECT_EQ(cnn_rescale(4, 1 << 30, -2), 1);    // 2 / 4 = 0.5 -> 1
  EXPECT_EQ(cnn_rescale(-4, 1 << 30, -2), -1);  // -0.5 -> -1 (away from zero)
  EXPECT_EQ(cnn_rescale(1000, INT32_MAX, 0), 1000);
}

// The fused form (one 64-bit multiply-accumulate and one shift, used by the DSP kernels) is the
// same rule: equal to cnn_rescale for every fusable multiplier and shift, on random values, the
// int32 extremes and the rounding ties of both steps.
TEST(CnnFixedPoint, FusedRescaleEqualsRescale) {
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int32_t> ua(INT32_MIN, INT32_MAX), um(1 << 30, INT32_MAX),
      us(-31, -1), usmall(-4096, 4096);
  EXPECT_FALSE(cnn_rescale_fusable(1 << 30, 0));
  EXPECT_FALSE(cnn_rescale_fusable(0, -5));
  EXPECT_TRUE(cnn_rescale_fusable(1 << 30, -31));
  for (int k = 0; k < 400000; ++k) {
    const int32_t m = k % 7 == 0 ? (k % 2 ? INT32_MAX : (1 << 30)) : um(rng);
    const int32_t s = us(rng);
    int32_t a = k < 200000 ? ua(rng) : usmall(rng);
    if (k % 1000 == 1) a = INT32_MAX;
    if (k % 1000 == 2) a = INT32_MIN;
    if (k % 1000 == 3) a = INT32_MIN + 1;
    ASSERT_TRUE(cnn_rescale_fusable(m, s));
    const CnnFusedRescale f = cnn_fuse_rescale(m, s);
    ASSERT_EQ(cnn_rescale_fused(a, f), cnn_rescale(a, m, s)) << a << " " << m << " " << s;
    if (a >= 0) {
      ASSERT_EQ(cnn_rescale_fused_nonnegative(a, f), cnn_rescale(a, m, s));
    }
  }
  // Ties: acc*M/2^31 = +-0.5 (step 1) and x/2^e = +-0.5 (step 2).
  for (int32_t s = -31; s <= -1; ++s) {
    for (int32_t a : {1, -1, 2, -2, 3, -3, 4, -4, 6, -6, 1 << 20, -(1 << 20), (1 << 20) + 1}) {
      const CnnFusedRescale f = cnn_fuse_rescale(1 << 30, s);
      EXPECT_EQ(cnn_rescale_fused(a, f), cnn_rescale(a, 1 << 30, s)) << a << " " << s;
    }
  }
}

TEST(CnnFixedPoint, RoundClampIsHalfAwayFromZeroAndSafeForNaN) {
  EXPECT_EQ(cnn_round_clamp(0.5f, -128, 127), 1);
  EXPECT_EQ(cnn_round_clamp(-0.5f, -128, 127), -1);
  EXPECT_EQ(cnn_round_clamp(0.49999997f, -128, 127), 0);  // no double rounding
  EXPECT_EQ(cnn_round_clamp(2.5f, -128, 127), 3);
  EXPECT_EQ(cnn_round_clamp(-2.4f, -128, 127), -2);
  EXPECT_EQ(cnn_round_clamp(1e30f, -128, 127), 127);
  EXPECT_EQ(cnn_round_clamp(-1e30f, -128, 127), -128);
  EXPECT_EQ(cnn_round_clamp(std::numeric_limits<float>::quiet_NaN(), -128, 127), -128);
}

}  // namespace
}  // namespace gpsplace::cnn::test
