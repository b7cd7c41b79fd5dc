// The int8 kernel check (cnn_kernel_check.hpp). Each case draws its data from a fixed-seed
// xorshift generator, runs the kernel under test into a buffer framed by guard bytes, and
// compares every output with the naive reference below (64-bit sums in the reference's own
// order, cnn_rescale and the clamp: the rule of cnn_kernels.hpp).
#include "cnn_kernel_check.hpp"

#include <string.h>

#include "gpsplace/cnn_fixed_point.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {
namespace {

// ---- data ----

struct Rng {
  uint32_t state;
  uint32_t next() {
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    return state;
  }
  int32_t uniform(int32_t lo, int32_t hi) {  // inclusive; unsigned arithmetic: no overflow
    const uint32_t span = static_cast<uint32_t>(hi) - static_cast<uint32_t>(lo) + 1u;
    const uint32_t r = span == 0 ? next() : next() % span;
    return static_cast<int32_t>(static_cast<uint32_t>(lo) + r);
  }
};

// How a case chooses its requantisation and biases.
enum class Mode {
  kTypical,   // shifts giving outputs across the int8 range, small biases
  kExtreme,   // multipliers 2^30 / 2^31 - 1, shifts -1 / -31, biases at the accumulator bound
  kShiftZero,     // some channel with shift 0 (not fusable: the generic requantisation path)
  kFineRounding   // shifts -1..-3 and small sums: both rounding steps decide many outputs
};

constexpr uint32_t kMaxSide = 9;
constexpr uint32_t kMaxIn = 16;
constexpr uint32_t kMaxOut = 26;
constexpr uint32_t kMaxFcIn = 640;
constexpr uint32_t kGuard = 32;
constexpr uint8_t kGuardByte = 0xa5;
constexpr uint32_t kMaxScratch = 8192;
constexpr uint32_t kMaxActivations = kMaxSide * kMaxSide * kMaxOut;

constexpr uint32_t max_u32(uint32_t a, uint32_t b) { return a > b ? a : b; }

alignas(16) int8_t g_in[max_u32(kMaxFcIn, kMaxSide * kMaxSide * kMaxIn)];
alignas(16) int8_t g_weights[kMaxOut * max_u32(kMaxFcIn, 9 * kMaxIn)];
int32_t g_bias[kMaxOut], g_multiplier[kMaxOut], g_shift[kMaxOut];
float g_scale[kMaxOut];
alignas(16) int8_t g_out[kMaxActivations + kGuard];
int8_t g_expect[kMaxActivations];
float g_out_f[kMaxOut + kGuard / 4];
alignas(16) int16_t g_out16[kMaxOut + kGuard / 2];
alignas(16) uint8_t g_scratch[kMaxScratch + kGuard];

void fill_s8(int8_t* p, uint32_t n, int32_t lo, int32_t hi, Rng* rng) {
  for (uint32_t i = 0; i < n; ++i) p[i] = static_cast<int8_t>(rng->uniform(lo, hi));
}

bool guard_intact(const uint8_t* p) {
  for (uint32_t i = 0; i < kGuard; ++i) {
    if (p[i] != kGuardByte) return false;
  }
  return true;
}

// Requantisation and biases of `outputs` channels of `row` weights each (already drawn), inputs
// with |x| <= max_abs_input, per `mode`: every |bias| + max|x| * sum|w| stays inside int32, as
// the section validator demands.
void draw_requantisation(Mode mode, uint32_t outputs, uint32_t row, int32_t max_abs_input,
                         int32_t typical_shift, Rng* rng) {
  for (uint32_t o = 0; o < outputs; ++o) {
    int64_t abs_weights = 0;
    for (uint32_t k = 0; k < row; ++k) {
      const int32_t w = g_weights[o * row + k];
      abs_weights += w < 0 ? -w : w;
    }
    const int64_t room = INT32_MAX - abs_weights * max_abs_input;  // largest admissible |bias|
    switch (mode) {
      case Mode::kTypical:
        g_multiplier[o] = rng->uniform(1 << 30, INT32_MAX);
        g_shift[o] = typical_shift + rng->uniform(-2, 2);
        g_bias[o] = rng->uniform(-20000, 20000);
        break;
      case Mode::kExtreme: {
        const uint32_t pick = rng->next() % 4;
        g_multiplier[o] = (pick & 1) ? INT32_MAX : (1 << 30);
        g_shift[o] = (pick & 2) ? -31 : -1;
        const int32_t edge = static_cast<int32_t>(room);
        g_bias[o] = (o % 3 == 0) ? edge : (o % 3 == 1 ? -edge : rng->uniform(-edge, edge));
        break;
      }
      case Mode::kShiftZero:
        g_multiplier[o] = rng->uniform(1 << 30, INT32_MAX);
        g_shift[o] = o % 2 == 0 ? 0 : typical_shift;
        g_bias[o] = rng->uniform(-20000, 20000);
        break;
      case Mode::kFineRounding:
        g_multiplier[o] = rng->uniform(1 << 30, INT32_MAX);
        g_shift[o] = rng->uniform(-3, -1);
        g_bias[o] = rng->uniform(-60, 60);
        break;
    }
  }
}

int8_t requantise_reference(int64_t acc, uint32_t o, int32_t z_out, int32_t lo) {
  int32_t q = z_out + cnn_rescale(static_cast<int32_t>(acc), g_multiplier[o], g_shift[o]);
  if (q < lo) q = lo;
  if (q > 127) q = 127;
  return static_cast<int8_t>(q);
}

struct Checker {
  void (*log)(const char*);
  CnnKernelCheckResult result;
  void expect(bool ok, const char* what) {
    ++result.checks;
    if (!ok) {
      ++result.failures;
      if (log != nullptr) log(what);
    }
  }
};

// ---- cases ----

struct ConvCase {
  uint32_t height, width, in_channels, out_channels;
};

// Table I's shapes (3 -> 12, 12 -> 10), their odd neighbours, the generic channel counts, single
// rows / columns / pixels.
const ConvCase kConvCases[] = {
    {1, 1, 1, 1},  {1, 2, 3, 2},  {2, 1, 2, 1},   {1, 5, 3, 3},   {5, 1, 3, 2},   {3, 3, 3, 12},
    {4, 6, 3, 12}, {3, 5, 3, 5},  {4, 4, 12, 10}, {5, 7, 12, 7},  {2, 3, 12, 1},  {3, 4, 4, 6},
    {3, 3, 5, 3},  {2, 5, 7, 4},  {6, 5, 2, 9},   {7, 3, 13, 16}, {9, 9, 1, 1},   {3, 9, 12, 11},
};

void check_conv(const ConvCase& cc, Mode mode, uint32_t seed, Checker* chk) {
  Rng rng{seed};
  const uint32_t h = cc.height, w = cc.width, ci = cc.in_channels, co = cc.out_channels;
  const int32_t zero_points[4] = {-128, 127, 0, 17};
  const int32_t z_in = mode == Mode::kExtreme ? zero_points[seed % 2] : zero_points[2 + seed % 2];
  const int32_t z_out = mode == Mode::kExtreme ? zero_points[(seed + 1) % 2] : -23;
  if (mode == Mode::kFineRounding) {  // x - z_in in [-20, 20], weights in [-1, 1]
    const int32_t lo = z_in - 20 < -128 ? -128 : z_in - 20;
    const int32_t hi = z_in + 20 > 127 ? 127 : z_in + 20;
    fill_s8(g_in, h * w * ci, lo, hi, &rng);
    fill_s8(g_weights, co * 9 * ci, -1, 1, &rng);
  } else {
    fill_s8(g_in, h * w * ci, -128, 127, &rng);
    fill_s8(g_weights, co * 9 * ci, -127, 127, &rng);
  }
  if (mode == Mode::kExtreme) {
    for (uint32_t k = 0; k < co * 9 * ci; k += 3) g_weights[k] = (k & 4) ? 127 : -127;
  }
  draw_requantisation(mode, co, 9 * ci, 255, ci >= 12 ? -12 : -10, &rng);
  const size_t scratch_bytes = cnn_conv3x3_s8_scratch_bytes(w, ci, co);
  if (scratch_bytes > kMaxScratch) {
    chk->expect(false, "cnn kernel check: conv scratch larger than the check's buffer");
    return;
  }
  const int32_t lows[2] = {z_out, -128};  // fused ReLU, none
  for (int32_t lo : lows) {
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x)
        for (uint32_t o = 0; o < co; ++o) {
          int64_t acc = g_bias[o];
          for (uint32_t ky = 0; ky < 3; ++ky)
            for (uint32_t kx = 0; kx < 3; ++kx) {
              const int32_t yy = static_cast<int32_t>(y + ky) - 1;
              const int32_t xx = static_cast<int32_t>(x + kx) - 1;
              if (yy < 0 || xx < 0 || yy >= static_cast<int32_t>(h) ||
                  xx >= static_cast<int32_t>(w)) {
                continue;
              }
              for (uint32_t i = 0; i < ci; ++i) {
                acc += int64_t{g_weights[((o * 3 + ky) * 3 + kx) * ci + i]} *
                       (g_in[(static_cast<uint32_t>(yy) * w + static_cast<uint32_t>(xx)) * ci + i] -
                        z_in);
              }
            }
          g_expect[(y * w + x) * co + o] = requantise_reference(acc, o, z_out, lo);
        }
    memset(g_out, kGuardByte, sizeof(g_out));
    memset(g_scratch, kGuardByte, sizeof(g_scratch));
    const CnnRequantisation rq{g_multiplier, g_shift, z_out, lo};
    cnn_conv3x3_s8(g_in, h, w, ci, z_in, g_weights, g_bias, co, rq, g_scratch, g_out);
    const uint32_t n = h * w * co;
    chk->expect(memcmp(g_out, g_expect, n) == 0, "cnn kernel check: conv3x3_s8 output differs");
    chk->expect(guard_intact(reinterpret_cast<const uint8_t*>(g_out) + n) &&
                    guard_intact(g_scratch + scratch_bytes),
                "cnn kernel check: conv3x3_s8 wrote outside its output or scratch");
  }
}

struct FcCase {
  uint32_t n_in, n_out;
};

// Tails of the 4-wide input loads (n_in % 4) and of the 4 / 2 / 1-row output blocks (n_out),
// Table I's FC2 (38 -> 20) and the golden network's FC1 (640 -> 26).
const FcCase kFcCases[] = {{1, 1},  {2, 3},   {3, 2},   {4, 4},  {5, 5},   {7, 6},
                           {8, 9},  {13, 1},  {38, 20}, {64, 7}, {301, 9}, {640, 26}};

void check_fc(const FcCase& fc, Mode mode, uint32_t seed, Checker* chk) {
  Rng rng{seed};
  const uint32_t ni = fc.n_in, no = fc.n_out;
  if (mode == Mode::kFineRounding) {
    fill_s8(g_in, ni, -20, 20, &rng);
    fill_s8(g_weights, ni * no, -1, 1, &rng);
  } else {
    fill_s8(g_in, ni, -128, 127, &rng);
    fill_s8(g_weights, ni * no, -127, 127, &rng);
  }
  if (mode == Mode::kExtreme) {
    for (uint32_t k = 0; k < ni; ++k) g_in[k] = (k & 1) ? 127 : -128;
  }
  draw_requantisation(mode, no, ni, 128, ni > 100 ? -14 : -10, &rng);
  int64_t acc[kMaxOut];
  for (uint32_t o = 0; o < no; ++o) {
    acc[o] = g_bias[o];
    for (uint32_t i = 0; i < ni; ++i) acc[o] += int64_t{g_weights[o * ni + i]} * g_in[i];
    g_scale[o] = 1e-4f * static_cast<float>(o + 1);
  }
  const int32_t z_out = mode == Mode::kExtreme ? 127 : 5;
  const int32_t lows[2] = {z_out, -128};
  for (int32_t lo : lows) {
    for (uint32_t o = 0; o < no; ++o) g_expect[o] = requantise_reference(acc[o], o, z_out, lo);
    memset(g_out, kGuardByte, sizeof(g_out));
    const CnnRequantisation rq{g_multiplier, g_shift, z_out, lo};
    cnn_fully_connected_s8(g_in, ni, g_weights, g_bias, no, rq, g_out);
    chk->expect(memcmp(g_out, g_expect, no) == 0 &&
                    guard_intact(reinterpret_cast<const uint8_t*>(g_out) + no),
                "cnn kernel check: fully_connected_s8 output differs or overruns");
  }
  // The 16-bit head's FC1: the same accumulators requantised to int16 (zero point 0, ReLU).
  {
    int16_t expect16[kMaxOut];
    for (uint32_t o = 0; o < no; ++o) {
      int32_t q = cnn_rescale(static_cast<int32_t>(acc[o]), g_multiplier[o], g_shift[o]);
      q = q < 0 ? 0 : (q > 32767 ? 32767 : q);
      expect16[o] = static_cast<int16_t>(q);
    }
    int16_t* out16 = g_out16;
    memset(g_out16, kGuardByte, sizeof(g_out16));
    const CnnRequantisation rq16{g_multiplier, g_shift, 0, 0};
    cnn_fully_connected_s8_to_s16(g_in, ni, g_weights, g_bias, no, rq16, out16);
    chk->expect(memcmp(out16, expect16, 2 * no) == 0 &&
                    guard_intact(reinterpret_cast<const uint8_t*>(out16 + no)),
                "cnn kernel check: fully_connected_s8_to_s16 output differs or overruns");
  }
  memset(g_out_f, kGuardByte, sizeof(g_out_f));
  cnn_fully_connected_s8_dequantise(g_in, ni, g_weights, g_bias, no, g_scale, g_out_f);
  bool same = guard_intact(reinterpret_cast<const uint8_t*>(g_out_f + no));
  for (uint32_t o = 0; o < no; ++o) {
    const float expect = g_scale[o] * static_cast<float>(static_cast<int32_t>(acc[o]));
    same = same && memcmp(&g_out_f[o], &expect, sizeof(float)) == 0;
  }
  chk->expect(same, "cnn kernel check: fully_connected_s8_dequantise output differs");
}

struct PoolCase {
  uint32_t height, width, channels;
};

const PoolCase kPoolCases[] = {{2, 2, 1}, {3, 5, 3},  {4, 6, 12}, {5, 7, 10},
                               {2, 4, 5}, {1, 3, 2},  {2, 9, 13}, {8, 8, 4}};

void check_pool(const PoolCase& pc, uint32_t seed, Checker* chk) {
  Rng rng{seed};
  const uint32_t h = pc.height, w = pc.width, c = pc.channels;
  fill_s8(g_in, h * w * c, -128, 127, &rng);
  const uint32_t oh = h / 2, ow = w / 2;
  for (uint32_t y = 0; y < oh; ++y)
    for (uint32_t x = 0; x < ow; ++x)
      for (uint32_t k = 0; k < c; ++k) {
        int8_t m = -128;
        for (uint32_t dy = 0; dy < 2; ++dy)
          for (uint32_t dx = 0; dx < 2; ++dx) {
            const int8_t v = g_in[((2 * y + dy) * w + 2 * x + dx) * c + k];
            m = v > m ? v : m;
          }
        g_expect[(y * ow + x) * c + k] = m;
      }
  memset(g_out, kGuardByte, sizeof(g_out));
  cnn_maxpool2x2_s8(g_in, h, w, c, g_out);
  const uint32_t n = oh * ow * c;
  chk->expect(memcmp(g_out, g_expect, n) == 0 &&
                  guard_intact(reinterpret_cast<const uint8_t*>(g_out) + n),
              "cnn kernel check: maxpool2x2_s8 output differs or overruns");
}

void check_relu(uint32_t count, int32_t zero_point, uint32_t seed, Checker* chk) {
  Rng rng{seed};
  fill_s8(g_out, count, -128, 127, &rng);
  memset(g_out + count, kGuardByte, kGuard);
  for (uint32_t i = 0; i < count; ++i) {
    g_expect[i] = g_out[i] > zero_point ? g_out[i] : static_cast<int8_t>(zero_point);
  }
  cnn_relu_s8(g_out, count, zero_point);
  chk->expect(memcmp(g_out, g_expect, count) == 0 &&
                  guard_intact(reinterpret_cast<const uint8_t*>(g_out) + count),
              "cnn kernel check: relu_s8 output differs or overruns");
}

}  // namespace

CnnKernelCheckResult cnn_kernel_check_run(void (*log)(const char* line)) {
  Checker chk{log, {0, 0}};
  const Mode modes[4] = {Mode::kTypical, Mode::kExtreme, Mode::kShiftZero, Mode::kFineRounding};
  uint32_t seed = 1;
  for (const ConvCase& c : kConvCases) {
    for (Mode m : modes) check_conv(c, m, seed++ * 2654435761u, &chk);
  }
  for (const FcCase& c : kFcCases) {
    for (Mode m : modes) check_fc(c, m, seed++ * 2654435761u, &chk);
  }
  for (const PoolCase& c : kPoolCases) check_pool(c, seed++ * 2654435761u, &chk);
  const uint32_t counts[5] = {1, 3, 4, 7, 33};
  const int32_t zero_points[3] = {-128, -19, 127};
  for (uint32_t count : counts) {
    for (int32_t z : zero_points) check_relu(count, z, seed++ * 2654435761u, &chk);
  }
  if (log != nullptr) {
    log(chk.result.failures == 0 ? "cnn kernel check: all checks passed"
                                 : "cnn kernel check: FAILED");
  }
  return chk.result;
}

}  // namespace gpsplace
