#include "gps/cost_placement.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "gps/cost_expansion.hpp"
#include "gps/time_weights.hpp"
#include "linear_system_fixture.hpp"

namespace gpsplace::gps {
namespace {

constexpr int kT = 20;
constexpr int kDX = 30;
constexpr int kDU = 6;

PlacementCostConfig ur10_cost(double action_weight) {
  PlacementCostConfig c;
  c.targets = {Eigen::Vector3d(0.6, 0.1, 0.3), Eigen::Vector3d(0.6, 0.15, 0.3), Eigen::Vector3d(0.62, 0.1, 0.25)};
  c.action_weight = action_weight;
  c.time_weights = time_weights(TimeWeightMode::kPaper, kT, 10.0);
  return c;
}

// A trajectory whose object points sit at distance ~`distance` from their targets.
void trajectory_near_targets(const PlacementCostConfig& c, double distance, std::mt19937_64& rng,
                             Eigen::MatrixXd* X, Eigen::MatrixXd* U) {
  *X = testing::random_matrix(kT, kDX, rng, 0.5);
  *U = testing::random_matrix(kT, kDU, rng, 0.1);
  for (int t = 0; t < kT; ++t) {
    for (std::size_t i = 0; i < c.targets.size(); ++i) {
      const Eigen::Vector3d off = testing::random_matrix(3, 1, rng, distance);
      X->block(t, c.point_offsets[i], 1, 3) = (c.targets[i] + off).transpose();
    }
  }
}

double relative_error(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric) {
  const double scale = std::max(analytic.norm(), numeric.norm());
  return scale == 0.0 ? 0.0 : (analytic - numeric).norm() / scale;
}

CostDerivatives eval(const PlacementCostConfig& c, const Eigen::MatrixXd& X, const Eigen::MatrixXd& U) {
  CostDerivatives d;
  EXPECT_EQ(placement_cost_derivatives(c, X, U, &d), Status::kOk);
  return d;
}

// Central differences of l_t and of the analytic gradients, per step, against lx, lu, lxx,
// luu, lux. Steps: h = 1e-6 (relative to unit-scale states); tolerance 1e-6 relative (Frobenius).
void check_all_derivatives(const PlacementCostConfig& c, const Eigen::MatrixXd& X, const Eigen::MatrixXd& U) {
  const double h = 1e-6;
  const CostDerivatives d = eval(c, X, U);
  Eigen::MatrixXd lx_fd(kT, kDX), lu_fd(kT, kDU);
  std::vector<Eigen::MatrixXd> lxx_fd(kT, Eigen::MatrixXd(kDX, kDX)), luu_fd(kT, Eigen::MatrixXd(kDU, kDU)),
      lux_fd(kT, Eigen::MatrixXd(kDU, kDX)), lxu_of_lu_fd(kT, Eigen::MatrixXd(kDU, kDX));
  for (int j = 0; j < kDX; ++j) {
    Eigen::MatrixXd Xp = X, Xm = X;
    Xp.col(j).array() += h;
    Xm.col(j).array() -= h;
    const CostDerivatives p = eval(c, Xp, U), m = eval(c, Xm, U);
    lx_fd.col(j) = (p.l - m.l) / (2 * h);
    for (int t = 0; t < kT; ++t) {
      lxx_fd[t].col(j) = (p.lx.row(t) - m.lx.row(t)).transpose() / (2 * h);
      lux_fd[t].col(j) = (p.lu.row(t) - m.lu.row(t)).transpose() / (2 * h);
    }
  }
  for (int j = 0; j < kDU; ++j) {
    Eigen::MatrixXd Up = U, Um = U;
    Up.col(j).array() += h;
    Um.col(j).array() -= h;
    const CostDerivatives p = eval(c, X, Up), m = eval(c, X, Um);
    lu_fd.col(j) = (p.l - m.l) / (2 * h);
    for (int t = 0; t < kT; ++t) {
      luu_fd[t].col(j) = (p.lu.row(t) - m.lu.row(t)).transpose() / (2 * h);
      lxu_of_lu_fd[t].row(j) = (p.lx.row(t) - m.lx.row(t)) / (2 * h);  // ∂lx/∂u_j = row j of lux
    }
  }
  EXPECT_LT(relative_error(d.lx, lx_fd), 1e-6);
  if (c.action_weight > 0.0) EXPECT_LT(relative_error(d.lu, lu_fd), 1e-6);
  else EXPECT_LT(lu_fd.norm(), 1e-8);
  for (int t = 0; t < kT; ++t) {
    EXPECT_LT(relative_error(d.lxx[t], lxx_fd[t]), 1e-6) << "t=" << t;
    if (c.action_weight > 0.0) EXPECT_LT(relative_error(d.luu[t], luu_fd[t]), 1e-6) << "t=" << t;
    else EXPECT_LT(luu_fd[t].norm(), 1e-8);
    // lux is exactly zero for this cost; both mixed differences must vanish.
    EXPECT_EQ(d.lux[t].norm(), 0.0);
    EXPECT_LT(lux_fd[t].norm(), 1e-8);
    EXPECT_LT(lxu_of_lu_fd[t].norm(), 1e-8);
  }
}

TEST(PlacementCost, DerivativesMatchFiniteDifferencesFarFromTarget) {
  std::mt19937_64 rng(21);
  const PlacementCostConfig c = ur10_cost(0.3);
  Eigen::MatrixXd X, U;
  trajectory_near_targets(c, 0.2, rng, &X, &U);
  check_all_derivatives(c, X, U);
}

TEST(PlacementCost, DerivativesMatchFiniteDifferencesNearTarget) {
  // d ≈ 5 mm: d² ≈ 7.5e-5 m², within an order of magnitude of ρ, where the log term's
  // curvature (including its −4 y yᵀ/(ρ+d²)² part) dominates.
  std::mt19937_64 rng(22);
  const PlacementCostConfig c = ur10_cost(0.0);
  Eigen::MatrixXd X, U;
  trajectory_near_targets(c, 0.005, rng, &X, &U);
  check_all_derivatives(c, X, U);
}

TEST(PlacementCost, ValueMatchesEquationSeven) {
  PlacementCostConfig c = ur10_cost(2.0);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(kT, kDX), U = Eigen::MatrixXd::Constant(kT, kDU, 0.1);
  for (int t = 0; t < kT; ++t) {
    for (int i = 0; i < 3; ++i) X.block(t, c.point_offsets[i], 1, 3) = c.targets[i].transpose();
  }
  X(5, 12) += 0.03;  // point 0 off by 3 cm in x at step 5
  X(5, 19) -= 0.04;  // point 2 off by 4 cm in y
  const CostDerivatives d = eval(c, X, U);
  const double d2 = 0.03 * 0.03 + 0.04 * 0.04;
  const double action = 0.5 * 2.0 * kDU * 0.01;
  EXPECT_NEAR(d.l(5), c.time_weights(5) * (10.0 * d2 + 0.1 * std::log(1e-5 + d2)) + action, 1e-12);
  EXPECT_NEAR(d.l(0), c.time_weights(0) * 0.1 * std::log(1e-5) + action, 1e-12);
  EXPECT_NEAR(placement_task_cost(c, X.row(5).transpose()), 10.0 * d2 + 0.1 * std::log(1e-5 + d2), 1e-12);
}

// The approach waypoint (beyond the paper): derivatives against finite differences with the
// points near the raised targets (where its log term is sharpest), the value as the sum of the
// two terms, and nothing added where its weight is zero.
PlacementCostConfig with_approach(PlacementCostConfig c) {
  c.approach_offset = Eigen::Vector3d(0.0, 0.0, 0.07);
  c.approach_weights = Eigen::VectorXd::Zero(kT);
  c.approach_weights.head(10).setConstant(1.5);
  return c;
}

TEST(PlacementCost, ApproachTermDerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(24);
  const PlacementCostConfig c = with_approach(ur10_cost(0.3));
  PlacementCostConfig raised = c;
  for (Eigen::Vector3d& p : raised.targets) p += c.approach_offset;
  Eigen::MatrixXd X, U;
  trajectory_near_targets(raised, 0.005, rng, &X, &U);
  check_all_derivatives(c, X, U);
  trajectory_near_targets(c, 0.2, rng, &X, &U);
  check_all_derivatives(c, X, U);
}

TEST(PlacementCost, ApproachTermAddsEquationSevenTowardsTheRaisedTargets) {
  const PlacementCostConfig plain = ur10_cost(0.0);
  const PlacementCostConfig c = with_approach(plain);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(kT, kDX), U = Eigen::MatrixXd::Zero(kT, kDU);
  for (int t = 0; t < kT; ++t) {
    for (int i = 0; i < 3; ++i) X.block(t, c.point_offsets[i], 1, 3) = c.targets[i].transpose();
  }
  X.col(14).array() += 0.03;  // point 0 3 cm above its target at every step
  const CostDerivatives a = eval(c, X, U), p = eval(plain, X, U);
  const double d2 = 0.0009, d2_raised = 0.04 * 0.04 + 2 * 0.07 * 0.07;
  EXPECT_NEAR(p.l(3), c.time_weights(3) * (10.0 * d2 + 0.1 * std::log(1e-5 + d2)), 1e-12);
  EXPECT_NEAR(a.l(3) - p.l(3), 1.5 * (10.0 * d2_raised + 0.1 * std::log(1e-5 + d2_raised)), 1e-12);
  for (int t = 10; t < kT; ++t) {
    EXPECT_EQ(a.l(t), p.l(t)) << "t=" << t;
    EXPECT_EQ(a.lx.row(t), p.lx.row(t)) << "t=" << t;
  }
  // Going up towards the waypoint lowers the cost at an early step: ∂l/∂z of point 0 < plain's.
  EXPECT_LT(a.lx(3, 14), p.lx(3, 14));
  // The task cost of a state (reports) stays eq. 7 towards the true targets.
  EXPECT_EQ(placement_task_cost(c, X.row(3).transpose()), placement_task_cost(plain, X.row(3).transpose()));
}

TEST(PlacementCost, RejectsBadConfig) {
  PlacementCostConfig c = ur10_cost(0.0);
  EXPECT_EQ(validate_placement_cost(c, kDX), Status::kOk);
  EXPECT_EQ(validate_placement_cost(c, 20), Status::kInvalidInput);  // offset 18 + 3 > 20
  c.targets.pop_back();
  EXPECT_EQ(validate_placement_cost(c, kDX), Status::kInvalidInput);
  PlacementCostConfig a = with_approach(ur10_cost(0.0));
  EXPECT_EQ(validate_placement_cost(a, kDX), Status::kOk);
  a.approach_weights = Eigen::VectorXd::Ones(kT - 1);  // not one weight per step
  EXPECT_EQ(validate_placement_cost(a, kDX), Status::kInvalidInput);
  a = with_approach(ur10_cost(0.0));
  a.approach_offset.z() = NAN;
  EXPECT_EQ(validate_placement_cost(a, kDX), Status::kInvalidInput);
  CostDerivatives d;
  EXPECT_EQ(placement_cost_derivatives(ur10_cost(0.0), Eigen::MatrixXd::Zero(kT - 1, kDX),
                                       Eigen::MatrixXd::Zero(kT - 1, kDU), &d),
            Status::kInvalidInput);
}

TEST(TimeWeights, PaperLinearConstantShapesAndSums) {
  const Eigen::VectorXd paper = time_weights(TimeWeightMode::kPaper, 20, 10.0);
  ASSERT_EQ(paper.size(), 20);
  // Σ_{t=1}^{10} t/40 = 1.375; Σ_{t=11}^{20} (3t/40 − 1/2) = 6.625; + ω̃_T = 10.
  EXPECT_NEAR(paper.sum(), 18.0, 1e-12);
  EXPECT_NEAR(paper(0), 1.0 / 40.0, 1e-15);
  EXPECT_NEAR(paper(9), 0.25, 1e-15);                 // t = T/2
  EXPECT_NEAR(paper(10), 3.0 * 11 / 40.0 - 0.5, 1e-15);  // t = T/2 + 1
  EXPECT_NEAR(paper(19), 1.0 + 10.0, 1e-15);          // ω_T + ω̃_T
  for (int i = 1; i < 19; ++i) EXPECT_GT(paper(i), paper(i - 1));

  const Eigen::VectorXd linear = time_weights(TimeWeightMode::kLinear, 20, 0.0);
  EXPECT_NEAR(linear.sum(), 21.0 / 2.0, 1e-12);
  EXPECT_NEAR(linear(19), 1.0, 1e-15);
  const Eigen::VectorXd constant = time_weights(TimeWeightMode::kConstant, 20, 0.0);
  EXPECT_EQ(constant, Eigen::VectorXd::Ones(20));
  EXPECT_NEAR(time_weights(TimeWeightMode::kConstant, 20, 10.0).sum(), 30.0, 1e-12);
  // Odd T: t ≤ T/2 means t ≤ 2 for T = 5.
  const Eigen::VectorXd odd = time_weights(TimeWeightMode::kPaper, 5, 0.0);
  EXPECT_NEAR(odd(1), 2.0 / 10.0, 1e-15);
  EXPECT_NEAR(odd(2), 9.0 / 10.0 - 0.5, 1e-15);
  EXPECT_EQ(time_weights(TimeWeightMode::kPaper, 0, 10.0).size(), 0);
  EXPECT_EQ(parse_time_weight_mode("linear"), TimeWeightMode::kLinear);
  EXPECT_FALSE(parse_time_weight_mode("Paper").has_value());
}

TEST(CostExpansion, AveragesSampleExpansionsAboutOrigin) {
  std::mt19937_64 rng(23);
  const PlacementCostConfig c = ur10_cost(0.2);
  SampleBatch batch;
  std::vector<CostDerivatives> derivs;
  for (int n = 0; n < 3; ++n) {
    Eigen::MatrixXd X, U;
    trajectory_near_targets(c, 0.05, rng, &X, &U);
    batch.X.push_back(X);
    batch.U.push_back(U);
    derivs.push_back(eval(c, X, U));
  }
  QuadraticCost q;
  Eigen::VectorXd mean_cost;
  ASSERT_EQ(expand_cost_about_samples(batch, derivs, &q, &mean_cost), Status::kOk);
  // For one sample the model reproduces value and gradient at that sample exactly; the
  // average model's value at a point y is the average of the per-sample Taylor models.
  const int dY = kDX + kDU;
  for (int t : {0, 7, 19}) {
    Eigen::VectorXd y(dY);
    y << batch.X[1].row(t).transpose(), batch.U[1].row(t).transpose();
    double expected = 0.0;
    for (int n = 0; n < 3; ++n) {
      Eigen::VectorXd yh(dY), g(dY);
      yh << batch.X[n].row(t).transpose(), batch.U[n].row(t).transpose();
      g << derivs[n].lx.row(t).transpose(), derivs[n].lu.row(t).transpose();
      Eigen::MatrixXd H(dY, dY);
      H << derivs[n].lxx[t], derivs[n].lux[t].transpose(), derivs[n].lux[t], derivs[n].luu[t];
      const Eigen::VectorXd dy = y - yh;
      expected += (derivs[n].l(t) + g.dot(dy) + 0.5 * dy.dot(H * dy)) / 3.0;
    }
    const double model = 0.5 * y.dot(q.Cm[t] * y) + y.dot(q.cv[t]) + q.cc(t);
    EXPECT_NEAR(model, expected, 1e-9 * std::max(1.0, std::abs(expected))) << "t=" << t;
    EXPECT_NEAR(mean_cost(t), (derivs[0].l(t) + derivs[1].l(t) + derivs[2].l(t)) / 3.0, 1e-12);
  }
}

}  // namespace
}  // namespace gpsplace::gps
