#pragma once
// Visited states carried to other targets, for the BADMM policy step (cnn.shifted_states, beyond
// the paper). Table VII trains the network at four targets: between them it has images but no
// actions. The placement task is the same wherever the fixture stands on the table, up to the
// arm's kinematics, so a trajectory that a vertex's controller drove to target a is, moved rigidly
// by Δ = b − a, a trajectory to target b. Per copy of an episode one target b is drawn uniformly
// over the training targets' box (target_position_images.hpp, widened by `margin`), and every
// visited state (q, qd) of the episode becomes
//   q'  = joint angles that put the object's points at x_k(q) + Δ (sim::solve_point_ik from the
//         previous step's q', the first from q; a state it cannot reach within 1 mm, or only
//         outside the joint limits, is left out),
//   qd' = A qd,  A = argmin ‖J(q') A − J(q)‖ (least squares; J the 3P × n Jacobian of the
//         object's points): the points move as they did,
// with x' built from (q', qd') as the runtime would (build_state) and the camera's image with the
// fixture at b. The policy step labels it with the vertex controller's action at the visited
// state, mapped the same way: u' = A u, so the commanded increment moves the points as u did
// (to first order; u is at most max_increment per joint). The dynamics of the position-controlled
// arm and of the contact are taken to move with the fixture; that is the approximation.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gpsplace/blob_view.hpp"
#include "sim/plant.hpp"
#include "train/cnn_rollout.hpp"
#include "train/target_position_images.hpp"

namespace gpsplace::host {

struct ShiftedStateConfig {
  int per_episode = 0;   // copies of every episode, each at its own drawn target (0 = off)
  double margin = 0.0;   // m beyond the training targets' box on each labelled axis
};

// The shifted states of one episode, copy by copy, each in time order.
struct ShiftedStates {
  std::vector<int> time_step;               // of each state
  std::vector<int> copy;                    // which copy (drawn target) it belongs to
  std::vector<Eigen::Vector3d> targets;     // b of each copy, base frame, m
  Eigen::MatrixXd source_X;                 // states × dX: the visited x each state comes from
  Eigen::MatrixXd X;                        // states × dX: x' as build_state makes it
  std::vector<Eigen::MatrixXd> action_map;  // A of each state, n × n: u' = A u, qd' = A qd
  ObservationLog observations;              // the image at b and x'[0 : J] (+ the step's phase)
  size_t count() const { return time_step.size(); }
};

// `visited` is the episode's observation log (J = 2n or dX values per step, starting with q and
// qd, and the phase last with the phase input) and `visited_X` its T × dX states; the episode
// ran with the fixture at `episode_target` (base frame, m). `plant` is reset to every drawn
// target (its physics state and fixture are lost; the caller resets it to its condition).
// Deterministic in `seed`. Throws std::invalid_argument if the log or the states do not match
// the plant (joints, image size) or T, or for a box without labelled axes or a negative count.
ShiftedStates shift_visited_states(sim::Plant& plant, const StateLayoutView& layout, const ObservationLog& visited,
                                   const Eigen::MatrixXd& visited_X, int T, const TargetPositionBox& box,
                                   const Eigen::Vector3d& episode_target, double attitude_rad, int copies,
                                   uint64_t seed);

// The Jacobian of the object's P points at q: 3P × n, column j the points' velocities for
// qd = e_j (sim::Plant::observe_at), base frame, m/rad.
Eigen::MatrixXd object_point_jacobian(const sim::Plant& plant, const Eigen::VectorXd& q);

}  // namespace gpsplace::host
