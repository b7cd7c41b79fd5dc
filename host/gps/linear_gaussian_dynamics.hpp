#pragma once
// Time-varying linear-Gaussian dynamics (paper eq. 2) and initial-state distribution:
//     x_{t+1} ~ N(Fm_t [x_t; u_t] + fv_t, dyn_covar_t),   x_0 ~ N(x0mu, x0sigma).
#include <vector>

#include <Eigen/Core>

namespace gpsplace::gps {

struct LinearGaussianDynamics {
  std::vector<Eigen::MatrixXd> Fm;         // T entries of dX×(dX+dU)
  std::vector<Eigen::VectorXd> fv;         // T entries of dX
  std::vector<Eigen::MatrixXd> dyn_covar;  // T entries of dX×dX, symmetric PSD
  Eigen::VectorXd x0mu;                    // dX
  Eigen::MatrixXd x0sigma;                 // dX×dX, symmetric PD
};

inline int horizon(const LinearGaussianDynamics& d) { return static_cast<int>(d.Fm.size()); }
inline int state_dim(const LinearGaussianDynamics& d) {
  return d.Fm.empty() ? 0 : static_cast<int>(d.Fm[0].rows());
}
inline int action_dim(const LinearGaussianDynamics& d) {
  return d.Fm.empty() ? 0 : static_cast<int>(d.Fm[0].cols() - d.Fm[0].rows());
}

}  // namespace gpsplace::gps
