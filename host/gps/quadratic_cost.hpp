#pragma once
// A quadratic model of a trajectory cost, per time step, over y_t = [x_t; u_t] (absolute
// coordinates, not deviations):
//     c_t(y) ≈ ½ yᵀ Cm_t y + yᵀ cv_t + cc_t.
// The trajectory optimiser takes one of these and nothing else about the cost, so other
// terms (the KL penalty to a previous controller, BADMM's policy terms and multipliers) are
// added by building a new QuadraticCost.
#include <vector>

#include <Eigen/Core>

namespace gpsplace::gps {

struct QuadraticCost {
  std::vector<Eigen::MatrixXd> Cm;  // T entries of (dX+dU)×(dX+dU), symmetric
  std::vector<Eigen::VectorXd> cv;  // T entries of dX+dU
  Eigen::VectorXd cc;               // T
};

inline int horizon(const QuadraticCost& c) { return static_cast<int>(c.Cm.size()); }

// Σ_t c_t evaluated at the state-action means mu[t] and covariances sigma[t]:
// E[c_t] = ½ tr(Cm_t Σ_t) + ½ μ_tᵀ Cm_t μ_t + μ_tᵀ cv_t + cc_t, returned per step.
Eigen::VectorXd expected_quadratic_cost(const QuadraticCost& cost,
                                        const std::vector<Eigen::VectorXd>& mu,
                                        const std::vector<Eigen::MatrixXd>& sigma);

}  // namespace gpsplace::gps
