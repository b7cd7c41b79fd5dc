#include "sim/task.hpp"

#include <cmath>

#include "sim/errors.hpp"
#include "sim/math_constants.hpp"

namespace gpsplace::sim {

const char* task_name(TaskKind kind) {
  switch (kind) {
    case TaskKind::kPeg: return "peg";
    case TaskKind::kBook: return "book";
    case TaskKind::kHanger: return "hanger";
  }
  return "?";
}

TaskConfig make_default_task_config(TaskKind kind) {
  TaskConfig c;
  c.kind = kind;
  c.start_q = {0.0, -1.49, 1.84, -1.92079632679489656, -kPi / 2.0, 0.0};
  switch (kind) {
    case TaskKind::kPeg:
      // Hole bottoms 0.16 m below the peg tip at the start; 6–21 cm apart.
      c.targets = {{-0.70, -0.16, 0.17}, {-0.62, -0.22, 0.17}, {-0.78, -0.08, 0.17},
                   {-0.66, -0.02, 0.17}};
      c.square_center = Eigen::Vector3d(-0.70, -0.16, 0.17);
      c.success_tolerance = 0.01;
      break;
    case TaskKind::kBook:
      // Shelf board tops 0.21 m below the book's bottom at the start; attitudes 30/60/90°.
      c.targets = {{-0.70, -0.16, 0.02}, {-0.64, -0.24, 0.02}, {-0.76, -0.08, 0.02}};
      c.attitudes_rad = {kPi / 6.0, kPi / 3.0, kPi / 2.0};
      c.square_center = Eigen::Vector3d(-0.70, -0.16, 0.02);
      c.success_tolerance = 0.03;
      break;
    case TaskKind::kHanger:
      // Rail tops 0.1 m below the hook at the start; the second one 6 cm across the rail, on
      // the side of the hook's opening.
      c.targets = {{-0.70, -0.16, 0.33}, {-0.70, -0.22, 0.31}};
      c.square_center = Eigen::Vector3d(-0.70, -0.16, 0.33);
      c.success_tolerance = 0.015;
      break;
  }
  return c;
}

std::vector<Eigen::Vector3d> Task::reference_points() const {
  const double a = config_.reference_point_offset, h = object_height();
  return {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(a, 0.0, h), Eigen::Vector3d(0.0, a, h)};
}

std::vector<Condition> Task::conditions() const {
  std::vector<Condition> out;
  if (config_.layout == TargetLayout::kCnnSquare) {
    const double h = 0.5 * config_.square_side;
    const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
    for (const auto& c : corners) {
      out.push_back(Condition{config_.square_center + Eigen::Vector3d(c[0], c[1], 0.0), 0.0});
    }
    return out;
  }
  for (size_t i = 0; i < config_.targets.size(); ++i) {
    const double att = config_.attitudes_rad.empty() ? 0.0 : config_.attitudes_rad[i];
    out.push_back(Condition{config_.targets[i], att});
  }
  return out;
}

Eigen::Isometry3d grasp_transform(double depth_below_flange) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // Rx(π)
  t.translation() = Eigen::Vector3d(0.0, 0.0, depth_below_flange);
  return t;
}

std::unique_ptr<Task> make_task(const TaskConfig& config) {
  const std::string name = std::string("task '") + task_name(config.kind) + "'";
  if (config.layout == TargetLayout::kList) {
    if (config.targets.empty()) throw ConfigError(name + ": no targets");
    if (!config.attitudes_rad.empty() && config.attitudes_rad.size() != config.targets.size()) {
      throw ConfigError(name + ": attitudes_deg has " +
                        std::to_string(config.attitudes_rad.size()) + " entries, targets has " +
                        std::to_string(config.targets.size()));
    }
  } else if (!(config.square_side > 0.0)) {
    throw ConfigError(name + ": square_side must be > 0");
  }
  if (!(config.success_tolerance > 0.0)) throw ConfigError(name + ": success_tolerance must be > 0");
  if (!(config.penetration_fraction > 0.0)) {
    throw ConfigError(name + ": penetration_fraction must be > 0");
  }
  switch (config.kind) {
    case TaskKind::kPeg: return make_peg_task(config);
    case TaskKind::kBook: return make_book_task(config);
    case TaskKind::kHanger: return make_hanger_task(config);
  }
  throw ConfigError(name + ": unknown task");
}

}  // namespace gpsplace::sim
