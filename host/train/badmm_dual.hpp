#pragma once
// BADMM's dual step for one condition (Levine et al. 2016, algorithm 1 line 6; the public GPS
// algorithm_badmm `_policy_dual_step`), after the trajectory step produced the new controller
// p_t(u|x) = N(K_t x + k_t, Quu_t⁻¹) and the CNN was trained towards it:
//
//   λ_t += ν_mean · ν_t · Quu_t · (1/N) Σ_s (μ_p(x_{s,t}) − μ_π(o_{s,t}))     (mean action)
//   Λ_t += ν_gain · ν_t · Quu_t · (K_t − K̂_t)                                  (gain; off by default)
//
// with ν_t the step's policy weight (the public code scales the dual step by it), μ_p = K x + k
// the controller's mean at the sample's state and μ_π the CNN's mean at its observation, K̂ the
// policy linearisation's gain. The sign convention is that of badmm_cost.hpp (λ > 0 taxes u).
//
// The policy weights follow the public "standard dual gradient step" (fixed_lg_step = 0):
//   ν_t ← clamp(ν_t + lg_step · KL_t(p ‖ π̂), 0, max_weight)
// with KL_t the per-step KL of the new controller's trajectory distribution to the policy's
// linearisation (trajectory_kl.hpp), lg_step from a per-iteration schedule (last entry repeats).
// The clamp at max_weight is an addition: it keeps an untrained CNN in the first iterations from
// pulling the controllers off the task.
//
// The CNN's supervised targets (badmm_trainer.cpp) include the multipliers: minimising the
// policy's part of the Lagrangian, −λ_tᵀ μ_π + ν_t ½ (μ_π − μ_p)ᵀ Quu_t (μ_π − μ_p), over μ_π
// gives μ_π = μ_p + (ν_t Quu_t)⁻¹ λ_t — see badmm_policy_target.
#include <vector>

#include <Eigen/Core>

#include "gps/linear_gaussian_policy.hpp"
#include "train/badmm_cost.hpp"

namespace gpsplace::host {

struct BadmmDualConfig {
  double policy_dual_rate = 0.1;        // ν_mean (public default)
  double policy_dual_rate_gain = 0.0;   // ν_gain (public policy_dual_rate_covar default)
  std::vector<double> lg_step_schedule{10.0};  // per iteration (public default 10)
  double initial_weight = 0.01;         // ν_t at the start (public init_pol_wt)
  double max_weight = 1e2;              // clamp of ν_t
};

// The multiplier update above for steps t < action_steps. X[s] (≥ action_steps rows) are the
// samples' states, policy_mean[s] (action_steps×dU) the CNN's mean actions there, `controller`
// the new controller with precisions `precision[t]` (its Quu_t).
void update_badmm_multipliers(const gps::LinearGaussianPolicy& controller,
                              const std::vector<Eigen::MatrixXd>& precision,
                              const std::vector<Eigen::MatrixXd>& X,
                              const std::vector<Eigen::MatrixXd>& policy_mean, int action_steps,
                              const BadmmDualConfig& config, BadmmPolicyTerms* terms);

// The ν_t step above with lg_step = schedule[min(iteration, size − 1)]; kl_per_step has T entries.
void update_policy_weights(const Eigen::VectorXd& kl_per_step, int iteration, int action_steps,
                           const BadmmDualConfig& config, BadmmPolicyTerms* terms);

// The CNN's target mean at one sample: μ_p + (ν_t Quu_t)⁻¹ λ_t (μ_p when ν_t = 0).
Eigen::VectorXd badmm_policy_target(const Eigen::VectorXd& controller_mean, const Eigen::MatrixXd& precision,
                                    const Eigen::VectorXd& lambda, double policy_weight);

// badmm_policy_target clamped per joint to ±max_increment (rad per step), the most the runtime
// executes (the blob's safety section): where the controller extrapolates far from its
// trajectory — at a stray CNN sample — its mean asks for increments that never happen, and the
// network should imitate the executed action instead of spending its capacity on those.
Eigen::VectorXd executable_policy_target(const Eigen::VectorXd& controller_mean, const Eigen::MatrixXd& precision,
                                         const Eigen::VectorXd& lambda, double policy_weight,
                                         const Eigen::VectorXd& max_increment);

}  // namespace gpsplace::host
