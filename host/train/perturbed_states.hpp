#pragma once
// States near a recorded trajectory, for the BADMM policy step. A real arm can only report the
// states it visited, so the network sees a few noisy neighbours of each trajectory (4 a
// condition at N = 5) and does not learn the controllers' feedback around them
// (tests/badmm/experiments/README.md). The simulator can do more: it poses the arm by forward
// kinematics at joint angles and rates drawn around every visited state,
//   q' = clamp(q + σ_q ε_q),  qd' = qd + σ_qd ε_qd,  ε ~ N(0, I),
// renders what the camera would see there (sim::Plant::render_at) and builds the controller's
// state x' from it as the runtime would (build_state), so the policy step can label x' with the
// controller's mean action K_t x' + k_t. The physics state is not touched; the object stays in
// the grasp and the fixture is the plant's current condition (that of the recorded episode).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gpsplace/blob_view.hpp"
#include "sim/plant.hpp"
#include "train/cnn_rollout.hpp"

namespace gpsplace::host {

struct PerturbedStateConfig {
  int per_step = 0;             // perturbed copies of every visited state t < T (0 = none)
  double joint_sigma = 0.01;    // σ_q, rad
  double velocity_sigma = 0.05; // σ_qd, rad/s
};

// The perturbed states of one episode: per_step copies of each of its T visited states, in
// time order (copy c of step t is row t · per_step + c).
struct PerturbedStates {
  std::vector<int> time_step;   // of each state
  Eigen::MatrixXd X;            // states × dX, x' as build_state makes it (float → double)
  ObservationLog observations;  // the image and x'[0 : J] (the CNN's input) of each state
  size_t count() const { return time_step.size(); }
};

// Whether `log` holds T steps of what the CNN reads on `plant` under `layout`: J = 2n or dX
// values a step (+ 1 with the phase input), images of the plant's camera size, 3 channels.
bool observation_log_fits(const sim::Plant& plant, const StateLayoutView& layout, const ObservationLog& log, int T);

// `visited` is the episode's observation log (J = 2n or dX; its joint info starts with q and qd
// of each step);
// `plant` must still hold that episode's condition. Deterministic in `seed`. Throws
// std::invalid_argument if the log does not match the plant (joints, image size) or T.
PerturbedStates perturb_visited_states(const sim::Plant& plant, const StateLayoutView& layout,
                                       const ObservationLog& visited, int T, const PerturbedStateConfig& config,
                                       uint64_t seed);

}  // namespace gpsplace::host
