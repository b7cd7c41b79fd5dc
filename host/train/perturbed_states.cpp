#include "train/perturbed_states.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>
#include <string>

#include "gpsplace/state.hpp"
#include "sim/image.hpp"
#include "train/rollout.hpp"

namespace gpsplace::host {

bool observation_log_fits(const sim::Plant& plant, const StateLayoutView& layout, const ObservationLog& log, int T) {
  const int n = plant.dofs();
  const sim::CameraConfig& cam = plant.plant_config().camera;
  const size_t image_bytes = static_cast<size_t>(cam.width) * cam.height * 3;
  const int dX = static_cast<int>(layout.state_dim);
  const int J = log.joint_dim;
  const int J_x = J - (log.phase_input ? 1 : 0);
  return (J_x == 2 * n || J_x == dX) && log.joint_info.size() == static_cast<size_t>(T) * J && log.width == cam.width &&
         log.height == cam.height && log.channels == 3 && log.images.size() == static_cast<size_t>(T) * image_bytes;
}

PerturbedStates perturb_visited_states(const sim::Plant& plant, const StateLayoutView& layout,
                                       const ObservationLog& visited, int T, const PerturbedStateConfig& config,
                                       uint64_t seed) {
  const int n = plant.dofs();
  const sim::CameraConfig& cam = plant.plant_config().camera;
  const size_t image_bytes = static_cast<size_t>(cam.width) * cam.height * 3;
  const int dX = static_cast<int>(layout.state_dim);
  // J: what the CNN reads, [q; qd] (2n) or all of x (dX), and the step's phase last with the
  // phase input (J_x + 1 values).
  const int J = visited.joint_dim;
  const int J_x = J - (visited.phase_input ? 1 : 0);
  if (!observation_log_fits(plant, layout, visited, T)) {
    throw std::invalid_argument("perturbed states: the observation log (" + std::to_string(visited.width) + "x" +
                                std::to_string(visited.height) + " images, " + std::to_string(visited.joint_dim) +
                                " state values) does not match the plant's camera and arm or T = " +
                                std::to_string(T));
  }
  if (config.per_step < 0 || !(config.joint_sigma >= 0.0) || !(config.velocity_sigma >= 0.0)) {
    throw std::invalid_argument("perturbed states: per_step and the sigmas must be >= 0");
  }
  PerturbedStates out;
  const size_t count = static_cast<size_t>(T) * static_cast<size_t>(config.per_step);
  out.X.setZero(static_cast<Eigen::Index>(count), dX);
  out.observations.width = cam.width;
  out.observations.height = cam.height;
  out.observations.channels = 3;
  out.observations.joint_dim = J;
  out.observations.phase_input = visited.phase_input;
  out.observations.images.reserve(count * image_bytes);
  out.observations.joint_info.reserve(count * J);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::VectorXd lower = plant.joint_lower(), upper = plant.joint_upper();
  Eigen::VectorXd q(n), qd(n);
  std::vector<float> x(static_cast<size_t>(dX));
  SensorFrame frame;
  sim::Image image;
  for (int t = 0; t < T; ++t) {
    const float* info = visited.joint_info.data() + static_cast<size_t>(t) * J;
    for (int c = 0; c < config.per_step; ++c) {
      for (int j = 0; j < n; ++j) {
        q[j] = std::min(upper[j], std::max(lower[j], info[j] + config.joint_sigma * normal(rng)));
        qd[j] = info[n + j] + config.velocity_sigma * normal(rng);
      }
      fill_sensor_frame(plant.observe_at(q, qd), &frame);
      build_state(layout, frame, x.data());
      const Eigen::Index row = static_cast<Eigen::Index>(out.time_step.size());
      for (int i = 0; i < dX; ++i) out.X(row, i) = x[static_cast<size_t>(i)];
      plant.render_at(q, image);
      out.observations.images.insert(out.observations.images.end(), image.rgb.begin(), image.rgb.end());
      // What the runtime's CNN reads: the first J_x entries of x as build_state made it, and the
      // visited step's phase.
      out.observations.joint_info.insert(out.observations.joint_info.end(), x.begin(), x.begin() + J_x);
      if (visited.phase_input) out.observations.joint_info.push_back(info[J - 1]);
      out.time_step.push_back(t);
    }
  }
  return out;
}

}  // namespace gpsplace::host
