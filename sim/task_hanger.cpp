// Hanger on a rail: constrained in height. Target frame F: origin on the top of the rail where
// the hook's inner top rests, z up, rail axis along y. The hook is an inverted U in the object's
// x–z plane (top bar, short back prong, long front stem ending in the shoulder bar that points
// away from the opening), so it can only reach its target by passing over the rail and coming
// down around it.
#include <cmath>

#include "sim/errors.hpp"
#include "sim/task.hpp"
#include "sim/translation_pose.hpp"

namespace gpsplace::sim {
namespace {

class HangerTask final : public Task {
 public:
  explicit HangerTask(const TaskConfig& config) : Task(config), g_(config.hanger) {
    if (!(g_.rail_radius > 0 && g_.rail_length > 0 && g_.clearance > 0 && g_.wire > 0 &&
          g_.hook_depth > 0 && g_.stem_length > g_.hook_depth && g_.shoulder_width > 0 &&
          g_.mass > 0 && g_.grasp_offset >= 0)) {
      throw ConfigError("task 'hanger': sizes and mass must be > 0, stem_length > hook_depth, "
                        "grasp_offset >= 0");
    }
    if (!(g_.hook_depth > 2.0 * g_.rail_radius)) {
      throw ConfigError("task 'hanger': hook_depth must exceed the rail's diameter");
    }
  }
  TaskKind kind() const override { return TaskKind::kHanger; }

  std::vector<ColouredShape> fixture(const Condition& condition) const override {
    const Colour metal{0.70, 0.70, 0.75}, post{0.45, 0.45, 0.50};
    const double r = g_.rail_radius;
    Eigen::Isometry3d rail = translation_pose(0, 0, -r);
    rail.rotate(Eigen::AngleAxisd(0.5 * 3.14159265358979323846, Eigen::Vector3d::UnitX()));
    std::vector<ColouredShape> out;
    out.push_back({make_cylinder(r, g_.rail_length, rail), metal});
    const double h = condition.target.z() - 2.0 * r;  // floor z = 0 up to the rail's underside
    if (h > 1e-3) {
      const double y = 0.5 * g_.rail_length - 0.02;
      for (double s : {-1.0, 1.0}) {
        out.push_back({make_box({0.03, 0.03, h}, translation_pose(0, s * y, -2.0 * r - 0.5 * h)), post});
      }
    }
    return out;
  }

  std::vector<ColouredShape> object_parts() const override {
    const Colour c{0.90, 0.60, 0.10};
    const double w = g_.wire, gap = gap_width();
    const double px = 0.5 * gap + 0.5 * w;
    return {
        {make_box({gap + 2 * w, w, w}, translation_pose(0, 0, 0.5 * w)), c},                         // top bar
        {make_box({w, w, g_.hook_depth}, translation_pose(-px, 0, -0.5 * g_.hook_depth)), c},         // back prong
        {make_box({w, w, g_.stem_length}, translation_pose(px, 0, -0.5 * g_.stem_length)), c},        // stem
        // Shoulder bar: from the stem outwards (+x) only, so that the space below the hook's
        // opening stays free and the hook can come down onto the rail from above.
        {make_box({g_.shoulder_width, w, w},
                  translation_pose(0.5 * gap + 0.5 * g_.shoulder_width, 0, -g_.stem_length - 0.5 * w)), c},
    };
  }
  double object_mass() const override { return g_.mass; }
  Eigen::Isometry3d flange_from_object() const override {
    return grasp_transform(g_.grasp_offset + g_.wire);
  }
  double object_height() const override { return g_.wire; }
  double clearance() const override { return g_.clearance; }

  bool corridor_ok(const Eigen::Isometry3d& target_from_object, double tol) const override {
    // Where the hook overlaps the rail in height, the rail must be between the prongs and the
    // hook's inner top must not be below the rail's top (the height constraint).
    const Eigen::Isometry3d object_from_target = target_from_object.inverse();
    const Eigen::Vector3d origin_in_target = target_from_object.translation();
    const Eigen::Vector3d axis_point(0.0, origin_in_target.y(), -g_.rail_radius);
    const Eigen::Vector3d c = object_from_target * axis_point;  // rail axis point in O
    const double r = g_.rail_radius;
    if (std::abs(origin_in_target.y()) > 0.5 * g_.rail_length) return true;  // beside the rail
    if (c.z() + r < -g_.hook_depth || c.z() - r > g_.wire) return true;    // above or below
    const double half_gap = 0.5 * gap_width();
    const bool between = std::abs(c.x()) <= half_gap - r + tol;
    const bool outside = std::abs(c.x()) >= half_gap + g_.wire + r - tol;
    if (outside) return true;
    return between && c.z() <= -r + tol;
  }

 private:
  double gap_width() const { return 2.0 * (g_.rail_radius + g_.clearance); }
  HangerGeometry g_;
};

}  // namespace

std::unique_ptr<Task> make_hanger_task(const TaskConfig& config) {
  return std::make_unique<HangerTask>(config);
}

}  // namespace gpsplace::sim
