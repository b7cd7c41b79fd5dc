#pragma once
// The object-placement cost of the paper (eq. 7), time-weighted (eqs. 8–9):
//     l_t = ω_t [α1 d_t² + α2 log(ρ + d_t²)] + ½ w_u ‖u_t‖²,
//     d_t² = Σ_i ‖p_i(x_t) − p*_i‖²,
// where p_i(x) = x[o_i .. o_i+2] are the object points' coordinates in the state (offsets o_i,
// UR10 default 12, 15, 18) and p*_i their targets, in metres. With y the stacked residuals
// (d² = ‖y‖², s = d²):
//     ∂l/∂y   = ω [2 α1 y + 2 α2 y/(ρ + s)]
//     ∂²l/∂y² = ω [2 α1 I + α2 (2 I/(ρ + s) − 4 y yᵀ/(ρ + s)²)]
// and lx, lxx scatter these onto the point entries of x. The action penalty is not
// time-weighted (it is an effort cost, not a task cost); lux = 0.
//
// Optionally (beyond the paper) an approach waypoint adds the same term towards the targets
// shifted by a fixed offset a (base frame), with its own weights ω^a_t:
//     l_t += ω^a_t [α1 d_a,t² + α2 log(ρ + d_a,t²)],   d_a,t² = Σ_i ‖p_i(x_t) − (p*_i + a)‖².
// With a above the fixture and ω^a on the early steps, the object comes over its target in
// free space before it goes down, instead of landing on the fixture beside it and sliding.
#include <vector>

#include <Eigen/Core>

#include "cost_derivatives.hpp"
#include "status.hpp"

namespace gpsplace::gps {

struct PlacementCostConfig {
  std::vector<int> point_offsets{12, 15, 18};  // index of p_i's x coordinate in the state
  std::vector<Eigen::Vector3d> targets;        // p*_i, one per offset, metres
  double alpha1 = 10.0;                        // 1/m²
  double alpha2 = 0.1;
  double rho = 1e-5;                           // m²
  double action_weight = 0.0;                  // w_u, 1/rad²
  Eigen::VectorXd time_weights;                // ω_t, length T (see time_weights.hpp)
  Eigen::Vector3d approach_offset = Eigen::Vector3d::Zero();  // a, metres, base frame
  Eigen::VectorXd approach_weights;            // ω^a_t, length T; empty: no approach term
};

// Checks the config against dims: one target per offset, offsets inside [0, dX−3], ρ > 0,
// T = time_weights.size() ≥ 1, approach_weights empty or of length T, everything finite.
// kInvalidInput otherwise.
Status validate_placement_cost(const PlacementCostConfig& config, int dX);

// The unweighted task cost α1 d² + α2 log(ρ + d²) of one state (for reports).
double placement_task_cost(const PlacementCostConfig& config, const Eigen::VectorXd& x);

// Cost and derivatives along one trajectory: X is T×dX, U is T×dU with T = time_weights.size().
Status placement_cost_derivatives(const PlacementCostConfig& config, const Eigen::MatrixXd& X,
                                  const Eigen::MatrixXd& U, CostDerivatives* out);

}  // namespace gpsplace::gps
