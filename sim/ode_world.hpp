#pragma once
// The ODE world of one plant: one rigid body per moving segment of a ChainModel, hinges with
// velocity-motor position servos, the held object's geoms on the last body, static fixture
// geoms and the floor. Owned by Plant; one per plant, rebuilt at every reset so that a reset
// restores every piece of solver state (bit-identical replays).
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/chain_model.hpp"
#include "sim/scene_config.hpp"
#include "sim/shape.hpp"

namespace gpsplace::sim {

struct WorldSpec {
  const ChainModel* model = nullptr;            // not owned; outlives the world
  Eigen::VectorXd q_start;                      // rad; bodies are created at this pose
  std::vector<Shape> fixture;                   // static solids, base frame
  std::vector<Shape> object;                    // held object, in the last segment's frame
  SegmentInertial object_inertial;              // in the last segment's frame; added to it
  double surface_layer = 0.0003;                // m (resolved, > 0)
};

class ArmWorld {
 public:
  // Throws std::runtime_error only on ODE allocation failure.
  ArmWorld(const PlantConfig& config, const WorldSpec& spec, uint64_t seed);
  ~ArmWorld();
  ArmWorld(const ArmWorld&) = delete;
  ArmWorld& operator=(const ArmWorld&) = delete;

  // One physics step of config.physics_dt: servo rates from q_cmd (already within the joint
  // limits), collision, constraint solve, integration.
  void step(const Eigen::VectorXd& q_cmd);

  const Eigen::VectorXd& q() const { return q_; }  // rad, unwrapped (no ±π jumps)
  Eigen::VectorXd qd() const;                      // rad/s
  Eigen::Isometry3d segment_pose(int segment) const;          // base <- segment frame
  Eigen::Vector3d point_velocity(int segment, const Eigen::Vector3d& base_point) const;
  Eigen::Vector3d angular_velocity(int segment) const;       // rad/s, base frame
  // Largest contact depth (m) between the held object and the fixture since construction, and
  // the number of such contacts in the last step.
  double max_object_contact_depth() const { return max_object_depth_; }
  int object_contacts_last_step() const { return object_contacts_; }
  uint64_t physics_steps() const { return steps_; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  Eigen::VectorXd q_, q_start_, raw_prev_, unwrapped_;
  double max_object_depth_ = 0.0;
  int object_contacts_ = 0;
  uint64_t steps_ = 0;
};

}  // namespace gpsplace::sim
