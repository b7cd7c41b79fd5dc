// Benchmarks of the simulation: real-time factor of scripted peg episodes (arm under servo,
// peg sliding into the hole, in contact with the block part of the time) and the render time of
// one 200×200 frame. Counters: real_time_factor (simulated s per wall s), us_per_physics_step.
#include <benchmark/benchmark.h>

#include "sim/plant.hpp"
#include "sim/point_ik.hpp"

namespace gpsplace::sim {
namespace {

std::vector<Eigen::VectorXd> peg_script(Plant& plant, int condition) {
  plant.reset(condition, 1);
  const ChainModel& model = plant.model();
  const int tip = find_link(model, model.tip_link);
  const std::vector<Eigen::Vector3d> targets = plant.target_points();
  const Eigen::Vector3d start = plant.observe().points[0] - targets[0];
  const Eigen::Vector3d above(0.002, 0.0, 0.08), below(0.002, 0.0, -0.005);
  std::vector<Eigen::VectorXd> out;
  Eigen::VectorXd q = plant.start_pose();
  auto go = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& to, int steps) {
    for (int k = 1; k <= steps; ++k) {
      std::vector<Eigen::Vector3d> goal = targets;
      for (Eigen::Vector3d& g : goal) g += from + (to - from) * (static_cast<double>(k) / steps);
      q = solve_point_ik(model, tip, q, plant.object_points_in_flange(), goal).q;
      out.push_back(q);
    }
  };
  go(start, above, 8);
  go(above, below, 10);
  while (static_cast<int>(out.size()) < plant.horizon()) out.push_back(q);
  return out;
}

void BM_PegEpisode(benchmark::State& state) {
  PlantConfig pc;
  pc.step_method = state.range(0) == 0 ? StepMethod::kWorldStep : StepMethod::kQuickStep;
  Plant plant(pc, make_default_task_config(TaskKind::kPeg));
  std::vector<std::vector<Eigen::VectorXd>> scripts;
  for (int c = 0; c < plant.num_conditions(); ++c) scripts.push_back(peg_script(plant, c));
  int episode = 0;
  for (auto _ : state) {
    const int c = episode % plant.num_conditions();
    plant.reset(c, static_cast<uint64_t>(episode));
    for (const Eigen::VectorXd& cmd : scripts[static_cast<size_t>(c)]) plant.step(cmd);
    benchmark::DoNotOptimize(plant.observe());
    ++episode;
  }
  const double simulated = plant.horizon() * plant.control_period();
  const double steps = simulated / plant.physics_dt();
  state.counters["real_time_factor"] =
      benchmark::Counter(simulated, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["us_per_physics_step"] = benchmark::Counter(
      steps * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) == 0 ? "dWorldStep" : "dWorldQuickStep(60)");
}
BENCHMARK(BM_PegEpisode)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Render200(benchmark::State& state) {
  const TaskKind kind = static_cast<TaskKind>(state.range(0));
  Plant plant(PlantConfig{}, make_default_task_config(kind));
  plant.reset(0, 0);
  Image image;
  for (auto _ : state) {
    plant.render(image);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.SetLabel(task_name(kind));
}
BENCHMARK(BM_Render200)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// The CNN experiments' 64×64 camera (peg), one sample per pixel or s × s (camera.supersampling).
void BM_Render64Supersampled(benchmark::State& state) {
  PlantConfig pc;
  pc.camera.width = pc.camera.height = 64;
  pc.camera.fx = pc.camera.fy = 83.2;
  pc.camera.cx = pc.camera.cy = 32.0;
  pc.camera.supersampling = static_cast<int>(state.range(0));
  Plant plant(pc, make_default_task_config(TaskKind::kPeg));
  plant.reset(0, 0);
  Image image;
  for (auto _ : state) {
    plant.render(image);
    benchmark::DoNotOptimize(image.rgb.data());
  }
}
BENCHMARK(BM_Render64Supersampled)->Arg(1)->Arg(4)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gpsplace::sim

BENCHMARK_MAIN();
