#pragma once
// A short episode the tests of this folder carry, perturb or shift: `steps` observed steps of the
// arm moving away from its start pose at condition 1, logged as the trainer logs a sampled
// episode (32 x 32 images, q and qd) and with the states build_state made from the same frames.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gpsplace/state.hpp"
#include "sim/plant.hpp"
#include "train/cnn_rollout.hpp"
#include "train/rollout.hpp"

namespace gpsplace::host::test {

struct VisitedEpisode {
  uint32_t dofs = 0;           // n, the arm's joints
  std::vector<float> offsets;  // P x 3, the layout's point offsets (m, flange frame)
  ObservationLog log;
  Eigen::MatrixXd X;           // steps x dX, as build_state made them
  Eigen::Vector3d target;      // the episode's fixture, base frame, m

  // x = [q; qd; points; point velocities] (gpsplace/state.hpp); the view borrows `offsets`, so
  // it is made where it is used and never outlives the episode.
  StateLayoutView layout() const {
    const auto points = static_cast<uint32_t>(offsets.size() / 3);
    return StateLayoutView{dofs, points, 2 * dofs + 6 * points, offsets.data()};
  }
};

// Joint 0 turns by 0.03 rad and joint 2 by -0.02 rad a step: the points move a few cm, away from
// the fixture, inside the joint limits.
inline VisitedEpisode visit_condition_one(sim::Plant& plant, int steps) {
  VisitedEpisode e;
  for (const Eigen::Vector3d& p : plant.object_points_in_flange())
    for (int r = 0; r < 3; ++r) e.offsets.push_back(static_cast<float>(p[r]));
  const int n = plant.dofs();
  e.dofs = static_cast<uint32_t>(n);
  const StateLayoutView layout = e.layout();
  e.log.width = e.log.height = 32;
  e.log.joint_dim = 2 * n;
  e.X.setZero(steps, layout.state_dim);
  plant.reset(1, 4);
  e.target = plant.condition(1).target;
  Eigen::VectorXd cmd = plant.start_pose();
  SensorFrame frame;
  std::vector<float> x(layout.state_dim);
  sim::Image image;
  for (int t = 0; t < steps; ++t) {
    cmd[0] += 0.03;
    cmd[2] -= 0.02;
    plant.step(cmd);
    fill_sensor_frame(plant.observe(), &frame);
    build_state(layout, frame, x.data());
    for (size_t i = 0; i < x.size(); ++i) e.X(t, static_cast<Eigen::Index>(i)) = x[i];
    for (int j = 0; j < n; ++j) e.log.joint_info.push_back(frame.q[j]);
    for (int j = 0; j < n; ++j) e.log.joint_info.push_back(frame.qd[j]);
    plant.render(image);
    e.log.images.insert(e.log.images.end(), image.rgb.begin(), image.rgb.end());
  }
  return e;
}

}  // namespace gpsplace::host::test
