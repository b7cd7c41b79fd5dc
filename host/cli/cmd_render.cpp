// `gpsplace render` — the camera image of a task's scene at the start of an episode:
//   render --task peg|book|hanger [--config FILE.yaml] [--condition I]
//          [--target x,y,z [--attitude-deg A]] --out FILE.png
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sim/config_yaml.hpp"
#include "sim/errors.hpp"
#include "sim/plant.hpp"
#include "sim/png_writer.hpp"

namespace gpsplace::cli {

int run_render(int argc, char** argv) {
  CLI::App app{"render the camera image of a task's scene to a PNG file", "gpsplace render"};
  std::string task, config, target_text, out;
  int condition = 0;
  double attitude_deg = 0.0;
  app.add_option("--task", task, "peg, book or hanger (default: the config's task, else peg)");
  app.add_option("--config", config, "YAML file with plant:/task: sections");
  app.add_option("--condition", condition, "condition index (default 0)")->check(CLI::NonNegativeNumber);
  app.add_option("--target", target_text, "any target x,y,z (m, base frame) instead of a condition");
  app.add_option("--attitude-deg", attitude_deg, "target attitude about z for --target (degrees)");
  app.add_option("--out", out, "PNG file to write")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    sim::SceneConfig scene;
    if (!config.empty()) scene = sim::load_scene_config(config);
    if (!task.empty()) {
      sim::TaskKind kind;
      if (!sim::parse_task_kind(task, &kind)) {
        std::fprintf(stderr, "gpsplace render: --task: expected peg, book or hanger, got '%s'\n", task.c_str());
        return 2;
      }
      if (config.empty()) {
        scene.task = sim::make_default_task_config(kind);
      } else if (scene.task.kind != kind) {
        std::fprintf(stderr, "gpsplace render: --task %s differs from the task of %s\n", task.c_str(),
                     config.c_str());
        return 2;
      }
    }
    sim::Plant plant(scene.plant, scene.task);
    if (!target_text.empty()) {
      std::vector<double> xyz;
      std::stringstream in(target_text);
      std::string item;
      try {
        while (std::getline(in, item, ',')) xyz.push_back(std::stod(item));
      } catch (const std::exception&) {
        xyz.clear();
      }
      if (xyz.size() != 3) {
        std::fprintf(stderr, "gpsplace render: --target: expected x,y,z (m), got '%s'\n", target_text.c_str());
        return 2;
      }
      plant.reset_to_target(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]), attitude_deg * M_PI / 180.0, 0);
    } else {
      if (condition >= plant.num_conditions()) {
        std::fprintf(stderr, "gpsplace render: --condition %d: the task has %d conditions\n", condition,
                     plant.num_conditions());
        return 2;
      }
      plant.reset(condition, 0);
    }
    sim::Image image;
    plant.render(image);
    std::string error;
    if (!sim::write_png(image, out, &error)) {
      std::fprintf(stderr, "gpsplace render: %s\n", error.c_str());
      return 1;
    }
    return 0;
  } catch (const sim::ModelError& e) {
    std::fprintf(stderr, "gpsplace render: %s\n", e.what());
    return 2;
  } catch (const sim::ConfigError& e) {
    std::fprintf(stderr, "gpsplace render: %s\n", e.what());
    return 2;
  }
}

}  // namespace gpsplace::cli
