// Peg insertion: constrained in all three directions. Target frame F: origin at the centre of
// the hole's floor (where the peg's tip goes), z up. The hole is square (side 2·(r + clearance))
// and built from four wall boxes and a floor plate, as ODE handles box contacts robustly.
#include <cmath>

#include "sim/errors.hpp"
#include "sim/task.hpp"
#include "sim/translation_pose.hpp"

namespace gpsplace::sim {
namespace {

class PegTask final : public Task {
 public:
  explicit PegTask(const TaskConfig& config) : Task(config), g_(config.peg) {
    if (!(g_.radius > 0 && g_.length > 0 && g_.clearance > 0 && g_.depth > 0 &&
          g_.floor_thickness > 0 && g_.mass > 0 && g_.grasp_offset >= 0)) {
      throw ConfigError("task 'peg': radius, length, clearance, depth, floor_thickness, mass "
                        "must be > 0 and grasp_offset >= 0");
    }
    if (!(g_.block_size > 2.0 * (g_.radius + g_.clearance) + 0.01)) {
      throw ConfigError("task 'peg': block_size must exceed the hole (2·(radius + clearance)) "
                        "by at least 1 cm");
    }
  }
  TaskKind kind() const override { return TaskKind::kPeg; }

  std::vector<ColouredShape> fixture(const Condition& condition) const override {
    const double hh = g_.radius + g_.clearance, b = 0.5 * g_.block_size, d = g_.depth;
    const Colour block{0.55, 0.35, 0.20}, table{0.45, 0.45, 0.50};
    std::vector<ColouredShape> out;
    // Walls: ±x span the full block width, ±y fill between them.
    out.push_back({make_box({b - hh, 2 * b, d}, translation_pose(0.5 * (hh + b), 0, 0.5 * d)), block});
    out.push_back({make_box({b - hh, 2 * b, d}, translation_pose(-0.5 * (hh + b), 0, 0.5 * d)), block});
    out.push_back({make_box({2 * hh, b - hh, d}, translation_pose(0, 0.5 * (hh + b), 0.5 * d)), block});
    out.push_back({make_box({2 * hh, b - hh, d}, translation_pose(0, -0.5 * (hh + b), 0.5 * d)), block});
    const double ft = g_.floor_thickness;
    out.push_back({make_box({2 * b, 2 * b, ft}, translation_pose(0, 0, -0.5 * ft)), block});
    const double support = condition.target.z() - ft;  // from the floor z = 0 to the plate
    if (support > 1e-3) {
      out.push_back({make_box({1.5 * b, 1.5 * b, support}, translation_pose(0, 0, -ft - 0.5 * support)), table});
    }
    return out;
  }

  std::vector<ColouredShape> object_parts() const override {
    return {{make_cylinder(g_.radius, g_.length, translation_pose(0, 0, 0.5 * g_.length)), {0.85, 0.10, 0.10}}};
  }
  double object_mass() const override { return g_.mass; }
  Eigen::Isometry3d flange_from_object() const override {
    return grasp_transform(g_.grasp_offset + g_.length);
  }
  double object_height() const override { return g_.length; }
  double clearance() const override { return g_.clearance; }

  bool corridor_ok(const Eigen::Isometry3d& target_from_object, double tol) const override {
    // Once the tip is below the block's top and over the block, it must be inside the hole:
    // its centre within ±clearance of the hole's axis, and not below the floor.
    const Eigen::Vector3d tip = target_from_object.translation();
    const double b = 0.5 * g_.block_size;
    if (tip.z() >= g_.depth - tol || std::abs(tip.x()) >= b || std::abs(tip.y()) >= b) return true;
    return std::abs(tip.x()) <= g_.clearance + tol && std::abs(tip.y()) <= g_.clearance + tol &&
           tip.z() >= -tol;
  }

 private:
  PegGeometry g_;
};

}  // namespace

std::unique_ptr<Task> make_peg_task(const TaskConfig& config) {
  return std::make_unique<PegTask>(config);
}

}  // namespace gpsplace::sim
