#pragma once
// The CNN's local linear-Gaussian form about one condition's samples from its own derivative:
// π̂_t(u|x) = N(K̂_t x + k̂_t, Ŝ_t) with, over the condition's N samples s at step t,
//     K̂_t = (1/N) Σ_s ∂μπ/∂x (o_{s,t})          (central differences in the robot input),
//     k̂_t = (1/N) Σ_s (μπ(o_{s,t}) − K̂_t x_{s,t}),
//     Ŝ_t = Σ_π + (1/N) Σ_s r_s r_sᵀ,  r_s = μπ(o_{s,t}) − K̂_t x_{s,t} − k̂_t,
// the image of each observation held fixed. The network reads x[0 : state_inputs) directly
// (its joint_info, cnn_rollout.hpp); K̂'s other columns are zero. Compared with the regression
// of badmm_policy_linearisation.hpp — μπ against x over a handful of samples, shrunk to the
// samples of all time steps — this holds no gain the network does not have: with N = 4
// samples against dX = 30 the regression also reads the trajectory's progress over time as
// state feedback, and those gains can make the fitted dynamics' closed loop diverge. What it
// leaves out is the image's own dependence on the state (the arm in view).
// Differences: step h_j = 0.01 joint_std_j (the network's joint normalisation), both sides.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cnn/policy_net.hpp"
#include "gps/linear_gaussian_policy.hpp"
#include "gps/status.hpp"

namespace gpsplace::host {

// One condition's observations in the network's layout: images N·T × H × W × C bytes,
// joint_info N·T × J (sample-major), X[s] ≥ T rows of the samples' states.
struct ConditionObservations {
  std::vector<uint8_t> images;
  std::vector<float> joint_info;
  std::vector<Eigen::MatrixXd> X;
  int steps = 0;  // T
};

// `out` gets `steps` ≥ T entries: steps beyond T copy step T − 1 (as the regression does).
// kInvalidInput on mismatched sizes or state_inputs outside [0, min(J, dX)];
// kNotPositiveDefinite when Ŝ_t cannot be factorised.
gps::Status fit_policy_jacobian_linearisation(const cnn::CnnPolicyNet& net, const ConditionObservations& samples,
                                              int state_inputs, const Eigen::MatrixXd& policy_covariance, int steps,
                                              gps::LinearGaussianPolicy* out);

}  // namespace gpsplace::host
