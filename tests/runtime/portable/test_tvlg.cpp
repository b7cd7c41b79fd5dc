// TVLG executor: double-precision reference, noise statistics, clamping, argument checks.
#include <math.h>
#include <string.h>

#include "cases.hpp"
#include "check.hpp"
#include "fixtures.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/tvlg.hpp"

namespace gpsplace::testing {
namespace {

Fixture g_fixture;
alignas(16) uint8_t g_blob[kFixtureMaxBlobBytes];
alignas(16) uint8_t g_arena_memory[2048];

struct Executor {
  BlobView blob;
  Arena arena;
  TvlgWorkspace ws;
};

// `max_increment` replaces the fixture's 0.05 rad (a large value disables clamping).
bool setup(const FixtureDims& dims, uint64_t seed, Executor* e, float max_increment = 0.05f) {
  if (!make_fixture(dims, seed, &g_fixture)) return false;
  for (uint32_t i = 0; i < dims.joints; ++i) g_fixture.max_increment[i] = max_increment;
  const size_t size = encode_fixture(g_fixture, g_blob, sizeof g_blob);
  if (size == 0 || blob_load(g_blob, size, &e->blob, nullptr) != Status::kOk) return false;
  if (runtime_arena_bytes(e->blob) > sizeof g_arena_memory) return false;
  arena_init(&e->arena, g_arena_memory, sizeof g_arena_memory);
  return tvlg_workspace_init(e->blob, &e->arena, &e->ws) == Status::kOk;
}

// u = K x + k + L eps in double from the stored (float) parameters.
void reference_u(const TvlgView& tv, uint32_t c, uint32_t t, const float* x, const float* eps,
                 double* u) {
  const uint32_t dx = tv.state_dim, du = tv.action_dim;
  const float* gain = tvlg_step_block(tv, c, t);
  const float* offset = gain + du * dx;
  const float* chol = offset + du;
  for (uint32_t i = 0; i < du; ++i) {
    double acc = offset[i];
    for (uint32_t j = 0; j < dx; ++j) acc += static_cast<double>(gain[j * du + i]) * x[j];
    for (uint32_t l = 0; l <= i; ++l) acc += static_cast<double>(chol[i * du + l]) * eps[l];
    u[i] = acc;
  }
}

void random_state(Rng* rng, uint32_t dx, float* x) {
  for (uint32_t j = 0; j < dx; ++j) x[j] = uniform_in(rng, -1.5f, 1.5f);
}

Executor g_exec;

void check_against_reference(const FixtureDims& dims) {
  GP_CHECK(setup(dims, 99, &g_exec, 10.0f));  // clamping is tested on its own below
  const TvlgView& tv = g_exec.blob.tvlg;
  Rng data, noise;
  rng_seed(&data, 5);
  rng_seed(&noise, 6);
  float x[kMaxStateDim], theta[kMaxJoints], inc[kMaxJoints], sp[kMaxJoints];
  double u[kMaxActionDim];
  for (uint32_t trial = 0; trial < 200; ++trial) {
    const uint32_t c = trial % tv.conditions, t = (trial * 7) % tv.horizon;
    random_state(&data, tv.state_dim, x);
    for (uint32_t i = 0; i < tv.action_dim; ++i) theta[i] = uniform_in(&data, -1.0f, 1.0f);
    const bool with_noise = (trial % 2) == 1;
    GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, c, t, x, theta, with_noise ? &noise : nullptr,
                              inc, sp),
                    Status::kOk);
    reference_u(tv, c, t, x, g_exec.ws.eps, u);
    for (uint32_t i = 0; i < tv.action_dim; ++i) {
      if (!with_noise) GP_CHECK(g_exec.ws.eps[i] == 0.0f);
      // |u| <= ~1: float accumulation over 30+6 terms stays within a few 1e-7.
      GP_CHECK_NEAR(g_exec.ws.u[i], u[i], 2e-6);
      GP_CHECK(fabs(u[i]) < 1.5);  // theta + u stays inside the +-3 rad limits: no clamping
      GP_CHECK_NEAR(inc[i], u[i], 2e-6);
      GP_CHECK(sp[i] == theta[i] + g_exec.ws.u[i]);
      GP_CHECK(inc[i] == sp[i] - theta[i]);
    }
  }
}

}  // namespace

void tvlg_step_matches_double_reference() { check_against_reference(kUr10Dims); }

void tvlg_generic_action_dim_matches_reference() {
  check_against_reference(FixtureDims{2, 5, 3, 2});  // dU = 3, dX = 18: the generic path
  check_against_reference(FixtureDims{1, 3, 6, 0});  // dU = 6 with odd/even dX = 12
  check_against_reference(FixtureDims{1, 3, 7, 1});  // dX = 20, dU = 7
}

void tvlg_noise_statistics_match_covariance() {
  GP_CHECK(setup(kUr10Dims, 3, &g_exec));
  const TvlgView& tv = g_exec.blob.tvlg;
  const uint32_t du = tv.action_dim, c = 2, t = 11;
  Rng data, noise;
  rng_seed(&data, 8);
  rng_seed(&noise, 9);
  float x[kMaxStateDim], theta[kMaxJoints] = {}, inc[kMaxJoints], sp[kMaxJoints];
  random_state(&data, tv.state_dim, x);
  GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, c, t, x, theta, nullptr, inc, sp), Status::kOk);
  double mean_u[kMaxActionDim];
  for (uint32_t i = 0; i < du; ++i) mean_u[i] = g_exec.ws.u[i];
  const int n = 20000;
  double sum[kMaxActionDim] = {}, cross[kMaxActionDim][kMaxActionDim] = {};
  for (int s = 0; s < n; ++s) {
    GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, c, t, x, theta, &noise, inc, sp), Status::kOk);
    for (uint32_t i = 0; i < du; ++i) {
      const double di = g_exec.ws.u[i] - mean_u[i];
      sum[i] += di;
      for (uint32_t l = 0; l < du; ++l) cross[i][l] += di * (g_exec.ws.u[l] - mean_u[l]);
    }
  }
  // Sigma = L L^T from the blob.
  const float* chol = tvlg_step_block(tv, c, t) + du * tv.state_dim + du;
  double sigma[kMaxActionDim][kMaxActionDim];
  for (uint32_t i = 0; i < du; ++i) {
    for (uint32_t l = 0; l < du; ++l) {
      double acc = 0;
      for (uint32_t m = 0; m < du; ++m) acc += static_cast<double>(chol[i * du + m]) * chol[l * du + m];
      sigma[i][l] = acc;
    }
  }
  for (uint32_t i = 0; i < du; ++i) {
    // Mean of N draws: standard error sqrt(Sigma_ii / N); allow 4.5 of them.
    GP_CHECK_NEAR(sum[i] / n, 0.0, 4.5 * sqrt(sigma[i][i] / n));
    for (uint32_t l = 0; l < du; ++l) {
      // Sample covariance about the known mean: standard error
      // sqrt((Sigma_ii Sigma_ll + Sigma_il^2) / N); allow 5 of them.
      const double se = sqrt((sigma[i][i] * sigma[l][l] + sigma[i][l] * sigma[i][l]) / n);
      GP_CHECK_NEAR(cross[i][l] / n, sigma[i][l], 5.0 * se);
    }
  }
}

void tvlg_clamps_increment_then_position() {
  FixtureDims dims{1, 2, 6, 3};
  GP_CHECK(make_fixture(dims, 4, &g_fixture));
  // Large offsets k make |u| exceed the max increment; tight limits on joint 4.
  const uint32_t dx = 30, du = 6, step = tvlg_step_floats(dx, du);
  const float k_values[6] = {0.3f, -0.3f, 0.01f, -0.02f, 0.2f, -0.2f};
  for (uint32_t b = 0; b < 2; ++b) {
    for (uint32_t e = 0; e < du * dx; ++e) g_fixture.steps[b * step + e] = 0.0f;
    for (uint32_t i = 0; i < du; ++i) g_fixture.steps[b * step + du * dx + i] = k_values[i];
  }
  g_fixture.lower[4] = -0.5f;
  g_fixture.upper[4] = 0.52f;
  g_fixture.lower[5] = -0.53f;
  g_fixture.upper[5] = 0.5f;
  const size_t size = encode_fixture(g_fixture, g_blob, sizeof g_blob);
  GP_CHECK(size != 0);
  GP_CHECK_STATUS(blob_load(g_blob, size, &g_exec.blob, nullptr), Status::kOk);
  arena_init(&g_exec.arena, g_arena_memory, sizeof g_arena_memory);
  GP_CHECK_STATUS(tvlg_workspace_init(g_exec.blob, &g_exec.arena, &g_exec.ws), Status::kOk);
  const float x[30] = {};
  const float theta[6] = {0.0f, 0.0f, 0.0f, 0.0f, 0.5f, -0.5f};
  float inc[6], sp[6];
  GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, 0, 1, x, theta, nullptr, inc, sp), Status::kOk);
  GP_CHECK(g_exec.ws.u[0] == 0.3f);  // the raw output is kept unclamped
  GP_CHECK(inc[0] == 0.05f && sp[0] == 0.05f);      // increment clamped to +m
  GP_CHECK(inc[1] == -0.05f && sp[1] == -0.05f);    // and to -m
  GP_CHECK(inc[2] == 0.01f && inc[3] == -0.02f);    // inside the bounds: untouched
  // Joint 4: 0.5 + clamp(0.2) = 0.55 -> position limit 0.52; increment is what was applied.
  GP_CHECK(sp[4] == 0.52f);
  GP_CHECK(inc[4] == 0.52f - 0.5f);
  // Joint 5: -0.5 + clamp(-0.2) = -0.55 -> lower limit -0.53.
  GP_CHECK(sp[5] == -0.53f);
  GP_CHECK(inc[5] == -0.53f - -0.5f);
}

namespace {

// u, setpoint and increment of one step in float, in the order tvlg.hpp documents (acc = k_i,
// += K_ij x_j for j = 0..dX-1, += L_il eps_l for l = 0..i, each product rounded before the add;
// this file is compiled with -ffp-contract=off on every build), then the clamp of tvlg_step.
void documented_order_step(const BlobView& blob, uint32_t c, uint32_t t, const float* x,
                           const float* theta, const float* eps, bool with_noise, float* u,
                           float* inc, float* sp) {
  const TvlgView& tv = blob.tvlg;
  const uint32_t dx = tv.state_dim, du = tv.action_dim;
  const float* gain = tvlg_step_block(tv, c, t);
  const float* offset = gain + du * dx;
  const float* chol = offset + du;
  for (uint32_t i = 0; i < du; ++i) {
    float acc = offset[i];
    for (uint32_t j = 0; j < dx; ++j) {
      const float product = gain[j * du + i] * x[j];
      acc = acc + product;
    }
    if (with_noise) {
      for (uint32_t l = 0; l <= i; ++l) {
        const float product = chol[i * du + l] * eps[l];
        acc = acc + product;
      }
    }
    u[i] = acc;
    const float m = blob.safety.max_increment[i];
    float step = acc > m ? m : acc;
    step = step < -m ? -m : step;
    float target = theta[i] + step;
    target = target > blob.safety.upper[i] ? blob.safety.upper[i] : target;
    target = target < blob.safety.lower[i] ? blob.safety.lower[i] : target;
    sp[i] = target;
    inc[i] = target - theta[i];
  }
}

bool same_bits(const float* a, const float* b, uint32_t n) { return memcmp(a, b, 4 * n) == 0; }

void check_documented_order_and_noise_stream(const FixtureDims& dims) {
  GP_CHECK(setup(dims, 31, &g_exec));  // the fixture's 0.05 rad max increment: clamps engage
  const TvlgView& tv = g_exec.blob.tvlg;
  Rng data, noise, reference;
  rng_seed(&data, 32);
  rng_seed(&noise, 33);
  rng_seed(&reference, 33);
  float x[kMaxStateDim], theta[kMaxJoints], inc[kMaxJoints], sp[kMaxJoints];
  float u_ref[kMaxActionDim], inc_ref[kMaxJoints], sp_ref[kMaxJoints], eps_ref[kMaxActionDim];
  // 1500 noisy steps: at dU = 6, 9000 draws of which about 250 take the slow ziggurat path.
  for (uint32_t trial = 0; trial < 2000; ++trial) {
    const uint32_t c = trial % tv.conditions, t = (trial * 3) % tv.horizon;
    random_state(&data, tv.state_dim, x);
    for (uint32_t i = 0; i < tv.action_dim; ++i) theta[i] = uniform_in(&data, -1.0f, 1.0f);
    const bool with_noise = (trial % 4) != 0;
    GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, c, t, x, theta,
                              with_noise ? &noise : nullptr, inc, sp),
                    Status::kOk);
    for (uint32_t i = 0; i < tv.action_dim; ++i) {
      eps_ref[i] = with_noise ? rng_gaussian(&reference) : 0.0f;
    }
    // The noise is exactly the generator's sequence of rng_gaussian draws.
    GP_CHECK(same_bits(g_exec.ws.eps, eps_ref, tv.action_dim));
    GP_CHECK(memcmp(noise.s, reference.s, sizeof noise.s) == 0);
    documented_order_step(g_exec.blob, c, t, x, theta, eps_ref, with_noise, u_ref, inc_ref,
                          sp_ref);
    GP_CHECK(same_bits(g_exec.ws.u, u_ref, tv.action_dim));
    GP_CHECK(same_bits(sp, sp_ref, tv.action_dim));
    GP_CHECK(same_bits(inc, inc_ref, tv.action_dim));
  }
}

}  // namespace

void tvlg_step_follows_documented_order_bit_for_bit() {
  check_documented_order_and_noise_stream(kUr10Dims);        // dU = 6, dX = 30
  check_documented_order_and_noise_stream(FixtureDims{1, 4, 6, 1});  // dU = 6, dX = 18
  check_documented_order_and_noise_stream(FixtureDims{2, 5, 3, 2});  // the generic path
}

namespace {

// Time step 1 of condition 0 gets gains of 3e38, finite and accepted by the loader, that
// overflow for x = (2, -2, 0, ...): row 0 gives K x = +Inf, row 1 (K_10 = K_11) Inf - Inf = NaN.
void check_overflowing_gains_are_refused(const FixtureDims& dims) {
  GP_CHECK(make_fixture(dims, 6, &g_fixture));
  const uint32_t dx = 2 * dims.joints + 6 * dims.points, du = dims.joints;
  float* gain = g_fixture.steps + tvlg_step_floats(dx, du);  // condition 0, t = 1
  gain[0 * du + 0] = 3e38f;  // K_00 (column-major: column j at j du)
  gain[0 * du + 1] = 3e38f;  // K_10
  gain[1 * du + 1] = 3e38f;  // K_11
  const size_t size = encode_fixture(g_fixture, g_blob, sizeof g_blob);
  GP_CHECK(size != 0);
  GP_CHECK_STATUS(blob_load(g_blob, size, &g_exec.blob, nullptr), Status::kOk);
  arena_init(&g_exec.arena, g_arena_memory, sizeof g_arena_memory);
  GP_CHECK_STATUS(tvlg_workspace_init(g_exec.blob, &g_exec.arena, &g_exec.ws), Status::kOk);
  float x[kMaxStateDim] = {};
  x[0] = 2.0f;
  x[1] = -2.0f;
  float theta[kMaxJoints];
  for (uint32_t i = 0; i < du; ++i) theta[i] = 0.1f * static_cast<float>(i) - 0.2f;
  theta[0] = 3.5f;  // beyond the upper limit 3: the hold is the limit, not theta
  Rng rng;
  rng_seed(&rng, 3);
  for (int noisy = 0; noisy < 2; ++noisy) {
    float inc[kMaxJoints], sp[kMaxJoints];
    GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, 0, 1, x, theta, noisy ? &rng : nullptr, inc, sp),
                    Status::kNonFiniteAction);
    GP_CHECK(g_exec.ws.u[1] != g_exec.ws.u[1]);  // NaN, kept for inspection
    GP_CHECK(sp[0] == 3.0f && inc[0] == 3.0f - 3.5f);
    for (uint32_t i = 1; i < du; ++i) GP_CHECK(sp[i] == theta[i] && inc[i] == 0.0f);
    // The other steps are untouched by the bad one.
    GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, 0, 0, x, theta, noisy ? &rng : nullptr, inc, sp),
                    Status::kOk);
  }
}

}  // namespace

void tvlg_refuses_an_action_that_overflows() {
  check_overflowing_gains_are_refused(FixtureDims{1, 2, 6, 3});  // the dU = 6 path of the target
  check_overflowing_gains_are_refused(FixtureDims{1, 2, 3, 2});  // the generic path
}

void tvlg_rejects_out_of_range_indices() {
  GP_CHECK(setup(kUr10Dims, 1, &g_exec));
  float x[30] = {}, theta[6] = {}, inc[6], sp[6];
  GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, 4, 0, x, theta, nullptr, inc, sp),
                  Status::kConditionOutOfRange);
  GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, 0, 20, x, theta, nullptr, inc, sp),
                  Status::kTimeOutOfRange);
  GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, 0, 0, nullptr, theta, nullptr, inc, sp),
                  Status::kNullArgument);
  GP_CHECK_STATUS(tvlg_step(g_exec.blob, &g_exec.ws, 3, 19, x, theta, nullptr, inc, sp), Status::kOk);
}

void arena_too_small_is_reported() {
  GP_CHECK(setup(kUr10Dims, 1, &g_exec));
  const size_t need = runtime_arena_bytes(g_exec.blob);
  GP_CHECK(need >= 4 * (30 + 6 + 6));
  // Exactly the advertised size works even from a misaligned start...
  Arena arena;
  arena_init(&arena, g_arena_memory + 1, need);
  TvlgWorkspace ws;
  GP_CHECK_STATUS(tvlg_workspace_init(g_exec.blob, &arena, &ws), Status::kOk);
  GP_CHECK(reinterpret_cast<uintptr_t>(ws.x) % 16 == 0);
  // ...and a smaller arena is refused.
  arena_init(&arena, g_arena_memory, 64);
  GP_CHECK_STATUS(tvlg_workspace_init(g_exec.blob, &arena, &ws), Status::kArenaTooSmall);
}

}  // namespace gpsplace::testing
