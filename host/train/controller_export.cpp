#include "train/controller_export.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "blob/blob_writer.hpp"

namespace gpsplace::host {

namespace {

double finite_limit(double v) {
  constexpr double kUnbounded = 1e3;  // rad: stands for "no limit" on a continuous joint
  if (!std::isfinite(v)) return v > 0 ? kUnbounded : -kUnbounded;
  return v;
}

}  // namespace

std::vector<uint8_t> export_controller_blob(const std::vector<gps::LinearGaussianPolicy>& policies,
                                            int steps, const DeploymentInfo& info) {
  if (policies.empty()) throw std::runtime_error("export: no controllers");
  const int dX = gps::state_dim(policies[0]);
  const int dU = gps::action_dim(policies[0]);
  const int M = static_cast<int>(policies.size());
  const int P = static_cast<int>(info.point_offsets.size());
  for (const auto& p : policies) {
    if (gps::horizon(p) < steps || gps::state_dim(p) != dX || gps::action_dim(p) != dU) {
      throw std::runtime_error("export: controllers have different dims or fewer than " +
                               std::to_string(steps) + " steps");
    }
  }
  if (static_cast<int>(info.condition_targets.size()) != M) {
    throw std::runtime_error("export: " + std::to_string(M) + " controllers but " +
                             std::to_string(info.condition_targets.size()) + " condition targets");
  }

  BlobSpec spec;
  spec.tvlg.resize(static_cast<uint32_t>(M), static_cast<uint32_t>(steps), static_cast<uint32_t>(dX),
                   static_cast<uint32_t>(dU));
  for (int m = 0; m < M; ++m) {
    for (int t = 0; t < steps; ++t) {
      // Row-major copies of K_t and the lower Cholesky factor L_t (Eigen is column-major).
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> K = policies[m].K[t];
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> L =
          policies[m].chol_pol_covar[t].triangularView<Eigen::Lower>();
      spec.tvlg.set_step(static_cast<uint32_t>(m), static_cast<uint32_t>(t), K.data(),
                         policies[m].k[t].data(), L.data());
    }
  }
  const int n = static_cast<int>(info.joint_lower.size());
  for (int j = 0; j < n; ++j) {
    spec.safety.lower.push_back(finite_limit(info.joint_lower[j]));
    spec.safety.upper.push_back(finite_limit(info.joint_upper[j]));
    spec.safety.max_increment.push_back(info.max_increment[j]);
  }
  spec.layout.joints = static_cast<uint32_t>(n);
  for (const auto& o : info.point_offsets) spec.layout.point_offsets.insert(spec.layout.point_offsets.end(), {o[0], o[1], o[2]});
  for (int m = 0; m < M; ++m) {
    if (static_cast<int>(info.condition_targets[m].size()) != P) {
      throw std::runtime_error("export: condition " + std::to_string(m) + " has " +
                               std::to_string(info.condition_targets[m].size()) + " targets, expected " +
                               std::to_string(P));
    }
    ConditionSpec c;
    for (const auto& p : info.condition_targets[m]) c.target_points.insert(c.target_points.end(), {p[0], p[1], p[2]});
    c.target_attitude_z = m < static_cast<int>(info.condition_attitudes.size()) ? info.condition_attitudes[m] : 0.0;
    spec.conditions.push_back(std::move(c));
  }
  try {
    return write_blob(spec);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("export: ") + e.what());
  }
}

}  // namespace gpsplace::host
