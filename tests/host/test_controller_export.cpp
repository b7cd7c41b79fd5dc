// Controllers exported by the trainer load in the runtime and execute u = K x + k exactly as the
// double-precision policy (to float round-off), clamped by the exported safety limits.
#include <gtest/gtest.h>

#include <random>

#include "blob/blob_writer.hpp"
#include "gpsplace/arena.hpp"
#include "gpsplace/tvlg.hpp"
#include "train/controller_export.hpp"

namespace gpsplace::host {
namespace {

DeploymentInfo ur10_like_info(int conditions) {
  DeploymentInfo info;
  info.joint_lower = Eigen::VectorXd::Constant(6, -6.0);
  info.joint_upper = Eigen::VectorXd::Constant(6, 6.0);
  info.max_increment = Eigen::VectorXd::Constant(6, 0.1);
  info.point_offsets = {{0, 0, 0.1}, {0.05, 0, 0.1}, {0, 0.05, 0.1}};
  for (int m = 0; m < conditions; ++m) {
    info.condition_targets.push_back({{0.1 * m, 0, 0}, {0.1 * m + 0.05, 0, 0}, {0.1 * m, 0.05, 0}});
    info.condition_attitudes.push_back(0.0);
  }
  return info;
}

gps::LinearGaussianPolicy random_policy(int T, int dX, int dU, std::mt19937_64& rng, double gain) {
  std::normal_distribution<double> g(0.0, gain);
  gps::LinearGaussianPolicy p = gps::make_policy(T, dX, dU);
  for (int t = 0; t < T; ++t) {
    p.K[t] = Eigen::MatrixXd::NullaryExpr(dU, dX, [&] { return g(rng); });
    p.k[t] = Eigen::VectorXd::NullaryExpr(dU, [&] { return g(rng); });
    Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(dU, dU, [&] { return g(rng); });
    EXPECT_EQ(gps::set_policy_covariance(t, A * A.transpose() * 1e-4 + 1e-4 * Eigen::MatrixXd::Identity(dU, dU), &p),
              gps::Status::kOk);
  }
  return p;
}

TEST(ControllerExport, RuntimeExecutesTheExportedGains) {
  std::mt19937_64 rng(3);
  const int T = 21, dX = 30, dU = 6, steps = 20;
  std::vector<gps::LinearGaussianPolicy> policies;
  for (int m = 0; m < 2; ++m) policies.push_back(random_policy(T, dX, dU, rng, 0.001));
  const DeploymentInfo info = ur10_like_info(2);
  ValidatedBlob blob;
  load_blob_bytes(export_controller_blob(policies, steps, info), &blob);
  ASSERT_EQ(blob.status, Status::kOk) << describe_blob_error(blob.error);
  EXPECT_EQ(blob.view.tvlg.conditions, 2u);
  EXPECT_EQ(blob.view.tvlg.horizon, static_cast<uint32_t>(steps));
  EXPECT_EQ(blob.view.tvlg.state_dim, static_cast<uint32_t>(dX));

  std::vector<uint8_t> memory(runtime_arena_bytes(blob.view));
  Arena arena;
  arena_init(&arena, memory.data(), memory.size());
  TvlgWorkspace ws;
  ASSERT_EQ(tvlg_workspace_init(blob.view, &arena, &ws), Status::kOk);
  std::uniform_real_distribution<double> ux(-1.0, 1.0);
  for (int m = 0; m < 2; ++m) {
    for (int t = 0; t < steps; t += 7) {
      std::vector<float> x(dX), theta(dU, 0.5f), inc(dU), sp(dU);
      Eigen::VectorXd xd(dX);
      for (int j = 0; j < dX; ++j) {
        x[j] = static_cast<float>(ux(rng));
        xd[j] = x[j];
      }
      ASSERT_EQ(tvlg_step(blob.view, &ws, m, t, x.data(), theta.data(), nullptr, inc.data(), sp.data()),
                Status::kOk);
      const Eigen::VectorXd u = policies[m].K[t] * xd + policies[m].k[t];
      for (int i = 0; i < dU; ++i) {
        const double expected = std::clamp(u[i], -0.1, 0.1);
        EXPECT_NEAR(inc[i], expected, 1e-5) << "m=" << m << " t=" << t << " i=" << i;
        EXPECT_NEAR(sp[i], 0.5 + expected, 1e-5);
      }
    }
  }
}

TEST(ControllerExport, RefusesMismatchedConditionTargets) {
  std::mt19937_64 rng(4);
  std::vector<gps::LinearGaussianPolicy> policies{random_policy(5, 30, 6, rng, 0.01)};
  EXPECT_THROW(export_controller_blob(policies, 5, ur10_like_info(2)), std::runtime_error);
  EXPECT_THROW(export_controller_blob(policies, 6, ur10_like_info(1)), std::runtime_error);
}

}  // namespace
}  // namespace gpsplace::host
