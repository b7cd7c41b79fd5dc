// Host benchmarks of the runtime hot paths (Google Benchmark):
//   BM_TvlgStepNoise    one TVLG step, dX = 30, dU = 6, with noise (6 Gaussian draws)
//   BM_TvlgStepMean     the same without noise
//   BM_BlobValidate     blob_load of a 4-condition, T = 20 UR10 blob (CRC + every field)
//   BM_Gaussian         one standard normal draw
//   BM_LoopStep         a full control tick: frame check, build_state, TVLG step
#include <benchmark/benchmark.h>

#include "portable/fixtures.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/loop.hpp"
#include "gpsplace/tvlg.hpp"

namespace {

using namespace gpsplace;
using namespace gpsplace::testing;

Fixture g_fixture;
alignas(16) uint8_t g_blob[kFixtureMaxBlobBytes];
alignas(16) uint8_t g_arena[1024];

struct Setup {
  size_t size = 0;
  BlobView view{};
  TvlgWorkspace ws{};
  Setup() {
    make_fixture(kUr10Dims, 1, &g_fixture);
    size = encode_fixture(g_fixture, g_blob, sizeof g_blob);
    blob_load(g_blob, size, &view, nullptr);
    Arena arena;
    arena_init(&arena, g_arena, sizeof g_arena);
    tvlg_workspace_init(view, &arena, &ws);
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

void step_benchmark(benchmark::State& state, bool noise) {
  Setup& s = setup();
  Rng rng;
  rng_seed(&rng, 1);
  float x[30], theta[6] = {}, inc[6], sp[6];
  for (int j = 0; j < 30; ++j) x[j] = 0.01f * j;
  uint32_t t = 0;
  for (auto _ : state) {
    tvlg_step(s.view, &s.ws, t & 3, t % 20, x, theta, noise ? &rng : nullptr, inc, sp);
    benchmark::DoNotOptimize(sp);
    ++t;
  }
}

void BM_TvlgStepNoise(benchmark::State& state) { step_benchmark(state, true); }
void BM_TvlgStepMean(benchmark::State& state) { step_benchmark(state, false); }

void BM_BlobValidate(benchmark::State& state) {
  Setup& s = setup();
  BlobView view;
  for (auto _ : state) {
    benchmark::DoNotOptimize(blob_load(g_blob, s.size, &view, nullptr));
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(s.size));
}

void BM_Gaussian(benchmark::State& state) {
  Rng rng;
  rng_seed(&rng, 2);
  for (auto _ : state) benchmark::DoNotOptimize(rng_gaussian(&rng));
}

void BM_LoopStep(benchmark::State& state) {
  Setup& s = setup();
  alignas(16) static uint8_t arena_memory[1024];
  Arena arena;
  arena_init(&arena, arena_memory, sizeof arena_memory);
  const LoopModel model{&s.view, loop_default_params()};
  Loop loop;
  loop_boot(model, &loop, &arena);
  Rng rng;
  rng_seed(&rng, 3);
  SensorFrame frame;
  make_frame(&rng, 6, &frame);
  uint32_t tick = 0;
  LoopOutput out;
  for (auto _ : state) {
    if (loop.state != LoopState::kRunning) loop_arm(model, &loop, tick & 3, tick, true, tick);
    loop_step(model, &loop, frame, ++tick, &out);
    benchmark::DoNotOptimize(out);
  }
}

BENCHMARK(BM_TvlgStepNoise);
BENCHMARK(BM_TvlgStepMean);
BENCHMARK(BM_BlobValidate);
BENCHMARK(BM_Gaussian);
BENCHMARK(BM_LoopStep);

}  // namespace
