#include "sim/point_ik.hpp"

#include <stdexcept>

#include <Eigen/Cholesky>

#include "sim/kinematics.hpp"

namespace gpsplace::sim {

PointIkResult solve_point_ik(const ChainModel& model, int link_index, const Eigen::VectorXd& q0,
                             const std::vector<Eigen::Vector3d>& points_in_link,
                             const std::vector<Eigen::Vector3d>& targets, int max_iterations) {
  if (points_in_link.empty() || points_in_link.size() != targets.size()) {
    throw std::invalid_argument("solve_point_ik: need as many targets as points (>= 1)");
  }
  const int n = model.dofs();
  const int rows = 3 * static_cast<int>(points_in_link.size());
  PointIkResult result;
  result.q = q0;
  Eigen::VectorXd err(rows);
  Eigen::MatrixXd jac(rows, n);
  auto residual = [&](const Eigen::VectorXd& q) {
    const Eigen::Isometry3d pose = link_pose(model, q, link_index);
    for (size_t i = 0; i < points_in_link.size(); ++i) {
      err.segment<3>(3 * static_cast<Eigen::Index>(i)) = targets[i] - pose * points_in_link[i];
    }
  };
  for (int it = 0; it < max_iterations; ++it) {
    residual(result.q);
    for (size_t i = 0; i < points_in_link.size(); ++i) {
      jac.block(3 * static_cast<Eigen::Index>(i), 0, 3, n) =
          point_jacobian(model, result.q, link_index, points_in_link[i]);
    }
    // (JᵀJ + λI) Δq = Jᵀ e, λ = 1e-9: well posed near singular poses, Gauss–Newton elsewhere.
    const Eigen::MatrixXd normal = jac.transpose() * jac + 1e-9 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd dq = normal.ldlt().solve(jac.transpose() * err);
    result.q += dq;
    result.iterations = it + 1;
    if (dq.norm() < 1e-12) break;
  }
  residual(result.q);
  double sum = 0.0;
  for (size_t i = 0; i < points_in_link.size(); ++i) {
    sum += err.segment<3>(3 * static_cast<Eigen::Index>(i)).norm();
  }
  result.mean_residual_m = sum / static_cast<double>(points_in_link.size());
  return result;
}

}  // namespace gpsplace::sim
