#pragma once
// The plant: a position-controlled arm (URDF in ODE) holding an object, in one task's scene.
// The trainer, the evaluator and the HIL harness use exactly this interface.
//
// Use: construct once, then per episode reset(condition, seed) (or reset_to_target for any
// target), then horizon() times { observe(); step(q_cmd); }, then metrics(). step() advances one
// control period (control_period(), e.g. 0.1 s) of physics at PlantConfig::physics_dt under the
// joint servo; q_cmd is the commanded joint position (rad; the GPS action is q_cmd − q, eq. 6),
// clamped to the joint limits. Same seed + same commands → bit-identical trajectory.
// A Plant owns its ODE world: not copyable, movable. Use one Plant per thread.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/chain_model.hpp"
#include "sim/image.hpp"
#include "sim/scene_config.hpp"
#include "sim/task.hpp"

namespace gpsplace::sim {

struct Observation {  // all in the base frame, SI units
  Eigen::VectorXd q, qd;          // joint positions (rad) and velocities (rad/s), n = chain dofs
  Eigen::Vector3d flange_pos;     // m
  Eigen::Matrix3d flange_rot;     // base <- flange
  Eigen::Vector3d flange_lin_vel, flange_ang_vel;   // m/s, rad/s
  std::vector<Eigen::Vector3d> points, point_vels;  // the object's P = 3 reference points
};

struct Metrics {
  double placement_error_m = 0.0;                 // mean distance of the P points to targets
  // Mean of the P points' offsets from their targets, base frame (m): says whether a miss is
  // beside the target (x, y) or above it (z; the peg in the hole's mouth, not down it).
  Eigen::Vector3d placement_offset_m = Eigen::Vector3d::Zero();
  std::optional<double> attitude_error_rad;       // about base z, in (−π, π]; book only
  bool constraint_ok = true;   // penetration within tolerance all episode, corridor held now
  bool success = false;        // placement_error_m < tolerance && constraint_ok
  // Diagnostics behind constraint_ok (m): deepest object–fixture contact reported by ODE, and
  // deepest sampled surface point of the object inside a fixture solid (checked every control
  // step), both since the last reset.
  double max_contact_depth_m = 0.0;
  double max_geometric_penetration_m = 0.0;
  bool corridor_ok = true;
};

class Plant {
 public:
  // Throws ModelError (URDF) or ConfigError (inconsistent config) on bad input.
  Plant(const PlantConfig& plant_config, const TaskConfig& task_config);
  ~Plant();
  Plant(Plant&&) noexcept;
  Plant& operator=(Plant&&) noexcept;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  int num_conditions() const;
  Condition condition(int index) const;
  // Arm at the start pose at rest, object grasped, fixture of condition `condition`; seeds ODE.
  // Throws std::out_of_range for a bad condition index.
  void reset(int condition, uint64_t seed);
  // Same for any target (anchor position, base frame, m) and attitude about base z (rad,
  // relative to the start attitude), e.g. interior points of the CNN square.
  void reset_to_target(const Eigen::Vector3d& target, double attitude_rad, uint64_t seed);
  // Advances one control period with commanded joint positions q_cmd (rad, n entries).
  void step(const Eigen::VectorXd& q_cmd);

  Observation observe() const;
  // What observe() would report with the arm at joint angles q (rad) and rates qd (rad/s), by
  // forward kinematics; the physics state is untouched. Throws std::invalid_argument for a
  // wrong size or a non-finite entry. For labelling states near a trajectory (CNN training).
  Observation observe_at(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const;
  Metrics metrics() const;  // valid at any time; evaluated on the current state
  void render(Image& out) const;  // camera image of the current scene (PlantConfig::camera)
  // The same scene (fixture, object in the grasp) with the arm posed at q (rad) by forward
  // kinematics; throws std::invalid_argument for a wrong size or a non-finite entry.
  void render_at(const Eigen::VectorXd& q, Image& out) const;

  const std::vector<Eigen::Vector3d>& object_points_in_flange() const;  // P points, flange frame
  std::vector<Eigen::Vector3d> target_points() const;  // of the current condition, base frame
  Eigen::Isometry3d target_frame() const;              // base <- F of the current condition
  Eigen::VectorXd joint_lower() const;       // rad (−inf for continuous joints)
  Eigen::VectorXd joint_upper() const;       // rad
  Eigen::VectorXd velocity_limits() const;   // rad/s
  Eigen::VectorXd effort_limits() const;     // N·m
  Eigen::VectorXd start_pose() const;        // rad
  double control_period() const;             // s
  double physics_dt() const;                 // s
  int horizon() const;                       // T
  int dofs() const;
  double elapsed_time() const;               // s since the last reset

  const ChainModel& model() const;
  const Task& task() const;
  const PlantConfig& plant_config() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace gpsplace::sim
