// CNN policy benchmarks (Google Benchmark), single thread, 200x200 RGB:
//   runtime float32 inference vs libtorch's forward pass on the same Table I network,
//   runtime int8 inference, the IV.A.3 variant and Table I with soft-argmax features (and its
//   libtorch forward); counters give arena and section bytes.
#include <benchmark/benchmark.h>

#include <string>

#include "cnn/cnn_export.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn/policy_net.hpp"
#include "cnn_test_util.hpp"

namespace {

using namespace gpsplace;
using namespace gpsplace::cnn;

struct Fixture {
  explicit Fixture(const CnnArchitecture& arch) : a(arch), net(arch, 1) {
    images = test::random_images(a, 4, 2);
    joints = test::random_joints(a, 4, 3);
    norm = fit_observation_normalisation(a, images.data(), joints.data(), 4,
                                         ImageNormalisation::kPerChannel);
    net.set_normalisation(norm);
    const CnnFloatWeights w = net.weights();
    std::string error;
    quantise_cnn(w, norm, images.data(), joints.data(), 4, &q, &error);
    float_model = std::make_unique<test::RuntimeModel>(export_cnn_section_float32(w),
                                                       export_observation_normalisation_section(norm));
    int8_model = std::make_unique<test::RuntimeModel>(export_cnn_section_int8(q, &error),
                                                      export_observation_normalisation_section(norm));
  }
  CnnArchitecture a;
  CnnPolicyNet net;
  std::vector<uint8_t> images;
  std::vector<float> joints;
  ObservationNormalisation norm;
  CnnInt8Model q;
  std::unique_ptr<test::RuntimeModel> float_model, int8_model;
};

Fixture& table_i() {
  static Fixture f(CnnArchitecture::table_i());
  return f;
}
Fixture& iv_a3() {
  static Fixture f(CnnArchitecture::section_iv_a3());
  return f;
}
Fixture& soft_argmax() {
  static Fixture f([] {
    CnnArchitecture a = CnnArchitecture::table_i();
    a.soft_argmax = true;
    return a;
  }());
  return f;
}

void run_runtime(benchmark::State& state, Fixture& f, bool int8) {
  const test::RuntimeModel& m = int8 ? *f.int8_model : *f.float_model;
  if (m.status != CnnStatus::kOk) {
    state.SkipWithError(cnn_status_name(m.status));
    return;
  }
  float action[6];
  for (auto _ : state) {
    m.infer(f.images.data(), f.joints.data(), action);
    benchmark::DoNotOptimize(action);
  }
  state.counters["arena_bytes"] = static_cast<double>(m.arena.size());
  state.counters["section_bytes"] = static_cast<double>(m.cnn.size());
}

void BM_RuntimeFloat_TableI(benchmark::State& s) { run_runtime(s, table_i(), false); }
void BM_RuntimeInt8_TableI(benchmark::State& s) { run_runtime(s, table_i(), true); }
void BM_RuntimeFloat_IVA3(benchmark::State& s) { run_runtime(s, iv_a3(), false); }
void BM_RuntimeInt8_IVA3(benchmark::State& s) { run_runtime(s, iv_a3(), true); }

void BM_RuntimeFloat_SoftArgmax(benchmark::State& s) { run_runtime(s, soft_argmax(), false); }
void BM_RuntimeInt8_SoftArgmax(benchmark::State& s) { run_runtime(s, soft_argmax(), true); }

void run_libtorch(benchmark::State& state, Fixture& f) {
  for (auto _ : state) {
    std::vector<float> a = f.net.forward(f.images.data(), f.joints.data(), 1);
    benchmark::DoNotOptimize(a.data());
  }
}
void BM_Libtorch_TableI(benchmark::State& s) { run_libtorch(s, table_i()); }
void BM_Libtorch_SoftArgmax(benchmark::State& s) { run_libtorch(s, soft_argmax()); }

BENCHMARK(BM_RuntimeFloat_TableI)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Libtorch_TableI)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RuntimeInt8_TableI)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RuntimeFloat_IVA3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RuntimeInt8_IVA3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RuntimeFloat_SoftArgmax)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Libtorch_SoftArgmax)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RuntimeInt8_SoftArgmax)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
