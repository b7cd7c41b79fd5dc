#include "quadratic_cost.hpp"

namespace gpsplace::gps {

Eigen::VectorXd expected_quadratic_cost(const QuadraticCost& cost,
                                        const std::vector<Eigen::VectorXd>& mu,
                                        const std::vector<Eigen::MatrixXd>& sigma) {
  const int T = horizon(cost);
  Eigen::VectorXd per_step = Eigen::VectorXd::Zero(T);
  for (int t = 0; t < T && t < static_cast<int>(mu.size()) && t < static_cast<int>(sigma.size());
       ++t) {
    per_step(t) = 0.5 * (cost.Cm[t].cwiseProduct(sigma[t])).sum() +
                  0.5 * mu[t].dot(cost.Cm[t] * mu[t]) + mu[t].dot(cost.cv[t]) + cost.cc(t);
  }
  return per_step;
}

}  // namespace gpsplace::gps
