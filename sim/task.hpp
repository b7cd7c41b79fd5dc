#pragma once
// A placement task: the held object, the fixture it goes into, the conditions (targets), the
// constraint and the success test.
//
// Frames. The object frame O is fixed to the flange: flange <- O = [Rx(π), anchor offset], so O's
// z is up while the tool points down, and O's origin is the object's *anchor* (peg tip, book
// bottom centre, hook's inner top). A condition's *target frame* F is base <- F =
// Translation(target) · Rz(yaw_ref + attitude), yaw_ref being O's yaw at the start pose: the
// object is exactly placed when O coincides with F. Fixtures are described in F, so a slot
// rotates with the condition's attitude.
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "sim/scene_config.hpp"
#include "sim/shape.hpp"

namespace gpsplace::sim {

struct Condition {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // base frame, m: the anchor's goal
  double attitude_rad = 0.0;                         // about base z, relative to yaw_ref
};

struct ColouredShape {
  Shape shape;
  Colour colour;
};

class Task {
 public:
  explicit Task(const TaskConfig& config) : config_(config) {}
  virtual ~Task() = default;
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;

  virtual TaskKind kind() const = 0;
  // Static geometry in the target frame F of `condition` (the condition gives the height of
  // supports standing on the floor z = 0).
  virtual std::vector<ColouredShape> fixture(const Condition& condition) const = 0;
  // The held object's parts in the object frame O.
  virtual std::vector<ColouredShape> object_parts() const = 0;
  virtual double object_mass() const = 0;        // kg
  virtual Eigen::Isometry3d flange_from_object() const = 0;
  virtual double object_height() const = 0;      // m from the anchor up to the object's top
  virtual double clearance() const = 0;          // m, the tightest clearance of the fixture
  // The task's corridor on the object's pose relative to its target (F <- O): e.g. the peg's tip
  // inside the hole once below the block's top. `tolerance` in m.
  virtual bool corridor_ok(const Eigen::Isometry3d& target_from_object, double tolerance) const = 0;
  virtual bool reports_attitude() const { return false; }

  // P = 3 reference points in O: the anchor (0, 0, 0) and (a, 0, H), (0, a, H) with
  // a = config.reference_point_offset and H = object_height(): together they fix the pose.
  std::vector<Eigen::Vector3d> reference_points() const;
  // The conditions from the config (a list, or the 4 vertices of the CNN square).
  std::vector<Condition> conditions() const;
  double penetration_tolerance() const { return config_.penetration_fraction * clearance(); }
  const TaskConfig& config() const { return config_; }

 private:
  TaskConfig config_;
};

// Throws ConfigError when the geometry is inconsistent (non-positive sizes, no targets, ...).
std::unique_ptr<Task> make_task(const TaskConfig& config);

// Per-kind constructors (task_peg.cpp, task_book.cpp, task_hanger.cpp).
std::unique_ptr<Task> make_peg_task(const TaskConfig& config);
std::unique_ptr<Task> make_book_task(const TaskConfig& config);
std::unique_ptr<Task> make_hanger_task(const TaskConfig& config);

// Rx(π) with the anchor `depth_below_flange` m along the flange z axis (down).
Eigen::Isometry3d grasp_transform(double depth_below_flange);

}  // namespace gpsplace::sim
