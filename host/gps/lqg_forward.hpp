#pragma once
// Forward pass: the Gaussian N(μ_t, Σ_t) over y_t = [x_t; u_t] induced by a linear-Gaussian
// controller on linear-Gaussian dynamics from x_0 ~ N(x0mu, x0sigma):
//     μ_t = [μx; K μx + k],   Σ_t = [Σx  Σx Kᵀ; K Σx  K Σx Kᵀ + pol_covar]
//     μx_{t+1} = Fm_t μ_t + fv_t,   Σx_{t+1} = Fm_t Σ_t Fm_tᵀ + dyn_covar_t.
#include <vector>

#include <Eigen/Core>

#include "linear_gaussian_dynamics.hpp"
#include "linear_gaussian_policy.hpp"
#include "quadratic_cost.hpp"
#include "status.hpp"

namespace gpsplace::gps {

struct TrajectoryDistribution {
  std::vector<Eigen::VectorXd> mu;     // T entries of dX+dU
  std::vector<Eigen::MatrixXd> sigma;  // T entries of (dX+dU)×(dX+dU)
};

Status lqg_forward(const LinearGaussianDynamics& dynamics, const LinearGaussianPolicy& policy,
                   TrajectoryDistribution* out);

// The Laplace estimate of the controller's cost: forward pass, then the expected quadratic
// cost per step (expected_quadratic_cost). `per_step` receives T values.
Status expected_trajectory_cost(const LinearGaussianDynamics& dynamics,
                                const LinearGaussianPolicy& policy, const QuadraticCost& cost,
                                Eigen::VectorXd* per_step);

}  // namespace gpsplace::gps
