// `gpsplace sim` — the simulator on its own:
//   sim fk    --urdf FILE --base NAME --link NAME --q q1,...,qn [--json]
//             forward kinematics of a link (m, base frame)
//   sim bench --task peg|book|hanger [--config FILE.yaml] --seconds S [--json]
//             real-time factor of scripted episodes (arm under servo, object in contact)
#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sim/chain_model.hpp"
#include "sim/config_yaml.hpp"
#include "sim/errors.hpp"
#include "sim/kinematics.hpp"
#include "sim/plant.hpp"
#include "sim/point_ik.hpp"

namespace gpsplace::cli {
namespace {

bool parse_numbers(const std::string& text, std::vector<double>* out) {
  out->clear();
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() && item.find_first_not_of(" \t", used) != std::string::npos) return false;
      out->push_back(v);
    } catch (const std::exception&) {
      return false;
    }
  }
  return !out->empty();
}

int run_fk(const std::string& urdf, const std::string& base, const std::string& link,
           const std::string& q_text, bool json) {
  const sim::ChainModel model = sim::load_chain_model_file(urdf, base, link);
  std::vector<double> q;
  if (!parse_numbers(q_text, &q)) {
    std::fprintf(stderr, "gpsplace sim fk: --q: expected comma-separated numbers, got '%s'\n", q_text.c_str());
    return 2;
  }
  if (static_cast<int>(q.size()) != model.dofs()) {
    std::fprintf(stderr, "gpsplace sim fk: --q has %zu values, the chain %s -> %s has %d joints\n",
                 q.size(), base.c_str(), link.c_str(), model.dofs());
    return 2;
  }
  const Eigen::Isometry3d pose =
      sim::link_pose(model, Eigen::Map<const Eigen::VectorXd>(q.data(), model.dofs()), link);
  const Eigen::Vector3d p = pose.translation();
  const Eigen::Matrix3d r = pose.linear();
  if (json) {
    nlohmann::json j;
    j["position"] = {p.x(), p.y(), p.z()};
    j["rotation"] = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) j["rotation"].push_back({r(i, 0), r(i, 1), r(i, 2)});
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("position (m): %.9f %.9f %.9f\nrotation:\n", p.x(), p.y(), p.z());
    for (int i = 0; i < 3; ++i) std::printf("  %.9f %.9f %.9f\n", r(i, 0), r(i, 1), r(i, 2));
  }
  return 0;
}

// Scripted peg-like episode per condition: approach above the target in 8 control steps, then
// come down 2 mm off the axis to 5 mm below the target in 10 (the object slides along the
// fixture into place, in contact), then hold for the rest of the horizon.
std::vector<Eigen::VectorXd> scripted_commands(sim::Plant& plant, int condition) {
  plant.reset(condition, 1);
  const sim::ChainModel& model = plant.model();
  const int tip = sim::find_link(model, model.tip_link);
  const std::vector<Eigen::Vector3d> targets = plant.target_points();
  const Eigen::Vector3d start = plant.observe().points[0] - targets[0];
  const Eigen::Matrix3d frame = plant.target_frame().linear();
  const Eigen::Vector3d above = frame * Eigen::Vector3d(0.002, 0.0, 0.08);
  const Eigen::Vector3d below = frame * Eigen::Vector3d(0.002, 0.0, -0.005);
  std::vector<Eigen::VectorXd> out;
  Eigen::VectorXd q = plant.start_pose();
  auto go = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& to, int steps) {
    for (int k = 1; k <= steps; ++k) {
      const Eigen::Vector3d offset = from + (to - from) * (static_cast<double>(k) / steps);
      std::vector<Eigen::Vector3d> goal = targets;
      for (Eigen::Vector3d& g : goal) g += offset;
      q = sim::solve_point_ik(model, tip, q, plant.object_points_in_flange(), goal).q;
      out.push_back(q);
    }
  };
  go(start, above, 8);
  go(above, below, 10);
  while (static_cast<int>(out.size()) < plant.horizon()) out.push_back(q);
  return out;
}

int run_bench(const std::string& task, const std::string& config, double seconds, bool json) {
  sim::SceneConfig scene;
  if (!config.empty()) scene = sim::load_scene_config(config);
  if (!task.empty()) {
    sim::TaskKind kind;
    if (!sim::parse_task_kind(task, &kind)) {
      std::fprintf(stderr, "gpsplace sim bench: --task: expected peg, book or hanger, got '%s'\n", task.c_str());
      return 2;
    }
    if (config.empty()) scene.task = sim::make_default_task_config(kind);
    else if (scene.task.kind != kind) {
      std::fprintf(stderr, "gpsplace sim bench: --task %s differs from the task of %s\n", task.c_str(), config.c_str());
      return 2;
    }
  }
  sim::Plant plant(scene.plant, scene.task);
  std::vector<std::vector<Eigen::VectorXd>> scripts;
  for (int c = 0; c < plant.num_conditions(); ++c) scripts.push_back(scripted_commands(plant, c));
  const double episode_time = plant.horizon() * plant.control_period();
  const int episodes = std::max(1, static_cast<int>(std::ceil(seconds / episode_time)));
  const auto t0 = std::chrono::steady_clock::now();
  long long contact_steps = 0;
  for (int e = 0; e < episodes; ++e) {
    const int c = e % plant.num_conditions();
    plant.reset(c, static_cast<uint64_t>(e));
    for (const Eigen::VectorXd& cmd : scripts[static_cast<size_t>(c)]) {
      plant.step(cmd);
      if (plant.metrics().max_contact_depth_m > 0.0) ++contact_steps;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double simulated = episodes * episode_time;
  const double steps = simulated / plant.physics_dt();
  const double contact_fraction = static_cast<double>(contact_steps) / (episodes * plant.horizon());
  if (json) {
    nlohmann::json j;
    j["real_time_factor"] = simulated / wall;
    j["physics_steps_per_s"] = steps / wall;
    j["simulated_s"] = simulated;
    j["wall_s"] = wall;
    j["control_steps_after_first_contact_fraction"] = contact_fraction;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("task %s: %.1f s simulated in %.3f s wall: real-time factor %.1f, %.0f physics steps/s\n",
                sim::task_name(scene.task.kind), simulated, wall, simulated / wall, steps / wall);
  }
  return 0;
}

}  // namespace

int run_sim(int argc, char** argv) {
  CLI::App app{"the simulator on its own: forward kinematics, benchmark", "gpsplace sim"};
  app.require_subcommand(1);
  std::string urdf = GPSPLACE_SIM_MODELS_DIR "/ur10.urdf", base = "base_link", link, q_text;
  bool json = false;
  CLI::App* fk = app.add_subcommand("fk", "forward kinematics of a link (m, base frame)");
  fk->add_option("--urdf", urdf, "URDF file (default: the UR10 model)");
  fk->add_option("--base", base, "base link of the chain");
  fk->add_option("--link", link, "link whose pose is printed")->required();
  fk->add_option("--q", q_text, "joint angles q1,...,qn (rad)")->required();
  fk->add_flag("--json", json, "print {\"position\": [...], \"rotation\": [[...], ...]}");
  std::string task, config;
  double seconds = 10.0;
  bool bench_json = false;
  CLI::App* bench = app.add_subcommand("bench", "real-time factor of scripted contact episodes");
  bench->add_option("--task", task, "peg, book or hanger (default peg, or the config's task)");
  bench->add_option("--config", config, "YAML file with plant:/task: sections");
  bench->add_option("--seconds", seconds, "simulated time to run (s)")->check(CLI::PositiveNumber);
  bench->add_flag("--json", bench_json, "print {\"real_time_factor\": R, \"physics_steps_per_s\": N}");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    if (fk->parsed()) return run_fk(urdf, base, link, q_text, json);
    if (task.empty() && config.empty()) task = "peg";
    return run_bench(task, config, seconds, bench_json);
  } catch (const sim::ModelError& e) {
    std::fprintf(stderr, "gpsplace sim: %s\n", e.what());
    return 2;
  } catch (const sim::ConfigError& e) {
    std::fprintf(stderr, "gpsplace sim: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace sim: %s\n", e.what());
    return 1;
  }
}

}  // namespace gpsplace::cli
