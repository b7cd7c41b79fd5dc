#pragma once
// The cost BADMM's trajectory step optimises for one condition (Levine et al., "End-to-end
// training of deep visuomotor policies", eq. 4 and algorithm 1; the public GPS algorithm_badmm),
// handed to optimize_trajectory_kl as its EtaCostBuilder. For a dual variable η > 0 and the
// policy weight ν_t ≥ 0 (pol_wt) at step t, the backward pass sees
//
//   c̃_t(x, u) = [ l_t(x, u) + λ_tᵀ u + uᵀ Λ_t x
//                 + η · (−log p̄_t(u|x)) + ν_t · (−log π̂_t(u|x)) ] / (η + ν_t)
//
// with l_t the quadratised task cost (eqs. 7–9), p̄ the previous controller (the trust region of
// eqs. 3–5), π̂ the CNN's linearisation (badmm_policy_linearisation.hpp) and λ_t, Λ_t the
// Lagrange multipliers of the constraint p(u|x) = π(u|x) on the mean action (λ) and on the gain
// (Λ). The minimiser of E[c̃] − H(p) is the max-entropy controller N(Kx + k, Quu⁻¹), so Quu is
// the precision of the new controller, the weight of the CNN's loss (eq. 11). For a
// linear-Gaussian q(u|x) = N(Gx + g, P⁻¹): −log q = ½ (u − Gx − g)ᵀ P (u − Gx − g) + const, i.e.
//   Cm += [GᵀPG  −GᵀP; −PG  P],  cv += [GᵀPg; −Pg],  cc += ½ gᵀPg
// (normalising constants dropped). Sign convention: λ_t > 0 makes larger u dearer, pushing the
// controller's mean down towards the policy's when μ_p > μ_π (badmm_dual.hpp raises λ then).
// Steps with ν_t = 0 and λ_t = 0, Λ_t = 0 reduce to the plain step kl_augmented_cost.
#include <vector>

#include <Eigen/Core>

#include "gps/linear_gaussian_policy.hpp"
#include "gps/quadratic_cost.hpp"
#include "gps/status.hpp"

namespace gpsplace::host {

// Per condition, carried across iterations; T entries each (the GPS horizon).
struct BadmmPolicyTerms {
  gps::LinearGaussianPolicy policy_linearisation;  // π̂_t
  std::vector<Eigen::VectorXd> lambda_mean;        // λ_t (dU), 1/rad in cost units
  std::vector<Eigen::MatrixXd> lambda_gain;        // Λ_t (dU×dX)
  Eigen::VectorXd policy_weight;                   // ν_t ≥ 0
};

// Zero multipliers and ν_t = initial_weight for t < action_steps, 0 beyond (the GPS horizon's
// last state has no action). The linearisation starts as zero gains, identity covariance.
BadmmPolicyTerms make_badmm_terms(int T, int dX, int dU, int action_steps, double initial_weight);

// c̃ above, for every step of `task`. kInvalidInput on mismatched sizes or η ≤ 0.
gps::Status badmm_augmented_cost(const gps::QuadraticCost& task, const gps::LinearGaussianPolicy& previous,
                                 const BadmmPolicyTerms& terms, double eta, gps::QuadraticCost* out);

}  // namespace gpsplace::host
