// Book placement: constrained in width. Target frame F: origin at the centre of the book's
// bottom face when placed (on the shelf board), z up, x across the slot (the book's thickness),
// y along it. Two partition boxes bound the slot; the board and a support stand below.
#include <cmath>

#include "sim/errors.hpp"
#include "sim/task.hpp"
#include "sim/translation_pose.hpp"

namespace gpsplace::sim {
namespace {

class BookTask final : public Task {
 public:
  explicit BookTask(const TaskConfig& config) : Task(config), g_(config.book) {
    if (!(g_.thickness > 0 && g_.length > 0 && g_.height > 0 && g_.clearance > 0 &&
          g_.partition_thickness > 0 && g_.partition_length > 0 && g_.partition_height > 0 &&
          g_.board_size > 0 && g_.board_thickness > 0 && g_.mass > 0 && g_.grasp_offset >= 0)) {
      throw ConfigError("task 'book': all sizes and the mass must be > 0, grasp_offset >= 0");
    }
    if (!(g_.partition_height < g_.height)) {
      throw ConfigError("task 'book': partition_height must be below the book's height "
                        "(the flange holds the book above the partitions)");
    }
  }
  TaskKind kind() const override { return TaskKind::kBook; }

  std::vector<ColouredShape> fixture(const Condition& condition) const override {
    const Colour wood{0.60, 0.45, 0.25}, support{0.45, 0.45, 0.50};
    const double px = 0.5 * g_.thickness + g_.clearance + 0.5 * g_.partition_thickness;
    const double ph = g_.partition_height;
    const Eigen::Vector3d partition(g_.partition_thickness, g_.partition_length, ph);
    std::vector<ColouredShape> out;
    out.push_back({make_box(partition, translation_pose(px, 0, 0.5 * ph)), wood});
    out.push_back({make_box(partition, translation_pose(-px, 0, 0.5 * ph)), wood});
    const double bt = g_.board_thickness;
    out.push_back({make_box({g_.board_size, g_.board_size, bt}, translation_pose(0, 0, -0.5 * bt)), wood});
    const double h = condition.target.z() - bt;
    if (h > 1e-3) {
      out.push_back({make_box({0.5 * g_.board_size, 0.5 * g_.board_size, h}, translation_pose(0, 0, -bt - 0.5 * h)),
                     support});
    }
    return out;
  }

  std::vector<ColouredShape> object_parts() const override {
    return {{make_box({g_.thickness, g_.length, g_.height}, translation_pose(0, 0, 0.5 * g_.height)),
             {0.10, 0.30, 0.80}}};
  }
  double object_mass() const override { return g_.mass; }
  Eigen::Isometry3d flange_from_object() const override {
    return grasp_transform(g_.grasp_offset + g_.height);
  }
  double object_height() const override { return g_.height; }
  double clearance() const override { return g_.clearance; }
  bool reports_attitude() const override { return true; }

  bool corridor_ok(const Eigen::Isometry3d& target_from_object, double tol) const override {
    // Once the book's bottom is below the partitions' top (along the partitions), its whole
    // footprint must be inside the slot: every bottom corner within ±(thickness/2 + clearance)
    // across it (width constraint).
    const double ht = 0.5 * g_.thickness, hl = 0.5 * g_.length;
    const double half_slot = ht + g_.clearance;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d p = target_from_object * Eigen::Vector3d(sx * ht, sy * hl, 0.0);
        if (p.z() < g_.partition_height - tol && std::abs(p.y()) < 0.5 * g_.partition_length &&
            std::abs(p.x()) > half_slot + tol) {
          return false;
        }
      }
    }
    return true;
  }

 private:
  BookGeometry g_;
};

}  // namespace

std::unique_ptr<Task> make_book_task(const TaskConfig& config) {
  return std::make_unique<BookTask>(config);
}

}  // namespace gpsplace::sim
