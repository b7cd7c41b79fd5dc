#pragma once
// A cost evaluated along one sampled trajectory, with its exact first and second derivatives.
#include <vector>

#include <Eigen/Core>

namespace gpsplace::gps {

struct CostDerivatives {
  Eigen::VectorXd l;                // T: cost per step
  Eigen::MatrixXd lx;               // T×dX: row t = ∂l_t/∂x_t
  Eigen::MatrixXd lu;               // T×dU: row t = ∂l_t/∂u_t
  std::vector<Eigen::MatrixXd> lxx;  // T entries of dX×dX: ∂²l_t/∂x_t²
  std::vector<Eigen::MatrixXd> luu;  // T entries of dU×dU: ∂²l_t/∂u_t²
  std::vector<Eigen::MatrixXd> lux;  // T entries of dU×dX: ∂²l_t/∂u_t∂x_t
};

}  // namespace gpsplace::gps
