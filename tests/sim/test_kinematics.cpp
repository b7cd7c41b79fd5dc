// Forward kinematics of the UR10 URDF against the public DH parameters, and the point Jacobian
// against central finite differences.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sim/chain_model.hpp"
#include "sim/kinematics.hpp"

namespace gpsplace::sim {
namespace {

const std::string kUr10 = GPSPLACE_SIM_MODELS_DIR "/ur10.urdf";

// Standard DH: T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i).
Eigen::Isometry3d ur10_dh(const Eigen::VectorXd& q) {
  const double pi = 3.14159265358979323846;
  const double d[6] = {0.1273, 0, 0, 0.163941, 0.1157, 0.0922};
  const double a[6] = {0, -0.612, -0.5723, 0, 0, 0};
  const double alpha[6] = {pi / 2, 0, 0, pi / 2, -pi / 2, 0};
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.rotate(Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()));
    step.translate(Eigen::Vector3d(a[i], 0, d[i]));  // Tz(d) Tx(a) commute with each other
    step.rotate(Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX()));
    t = t * step;
  }
  return t;
}

TEST(Kinematics, Ur10FlangeMatchesDhForRandomJointAngles) {
  const ChainModel model = load_chain_model_file(kUr10, "base_link", "tool0");
  ASSERT_EQ(model.dofs(), 6);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-2.0 * 3.14159265358979323846, 2.0 * 3.14159265358979323846);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = angle(rng);
    const Eigen::Isometry3d fk = link_pose(model, q, "tool0");
    const Eigen::Isometry3d dh = ur10_dh(q);
    EXPECT_LT((fk.translation() - dh.translation()).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT((fk.linear() - dh.linear()).norm(), 1e-9) << "trial " << trial;
  }
}

TEST(Kinematics, ZeroPoseIsTheStretchedUr10) {
  const ChainModel model = load_chain_model_file(kUr10, "base_link", "tool0");
  const Eigen::Isometry3d fk = link_pose(model, Eigen::VectorXd::Zero(6), "tool0");
  // At q = 0 the UR10 points along −x: x = a2 + a3, y = −(d4 + d6)... from DH by hand:
  // p = (a2 + a3, −d4 − d6, d1 − d5).
  EXPECT_NEAR(fk.translation().x(), -0.612 - 0.5723, 1e-12);
  EXPECT_NEAR(fk.translation().y(), -0.163941 - 0.0922, 1e-12);
  EXPECT_NEAR(fk.translation().z(), 0.1273 - 0.1157, 1e-12);
}

TEST(Kinematics, PointJacobianMatchesFiniteDifferences) {
  const ChainModel model = load_chain_model_file(kUr10, "base_link", "tool0");
  const int tip = find_link(model, "tool0");
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), offset(-0.2, 0.2);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = angle(rng);
    const Eigen::Vector3d p(offset(rng), offset(rng), offset(rng));
    const Eigen::Matrix3Xd jac = point_jacobian(model, q, tip, p);
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Vector3d fd = (link_pose(model, qp, tip) * p - link_pose(model, qm, tip) * p) / (2 * h);
      EXPECT_LT((fd - jac.col(j)).norm(), 1e-8) << "trial " << trial << " joint " << j;
    }
  }
}

TEST(Kinematics, JacobianOfAnInnerLinkHasZeroColumnsForLaterJoints) {
  const ChainModel model = load_chain_model_file(kUr10, "base_link", "tool0");
  const int forearm = find_link(model, "forearm_link");
  ASSERT_GE(forearm, 0);
  Eigen::VectorXd q(6);
  q << 0.3, -1.0, 1.2, -0.4, 0.5, 0.6;
  const Eigen::Matrix3Xd jac = point_jacobian(model, q, forearm, Eigen::Vector3d(-0.3, 0, 0.05));
  EXPECT_GT(jac.col(2).norm(), 0.1);  // the elbow moves the forearm
  for (int j = 3; j < 6; ++j) EXPECT_EQ(jac.col(j).norm(), 0.0);
}

TEST(Kinematics, LumpsFixedLinksAndTheirInertials) {
  const ChainModel model = load_chain_model_file(kUr10, "base_link", "tool0");
  ASSERT_EQ(model.links.size(), 8u);
  EXPECT_EQ(model.links.back().name, "tool0");
  EXPECT_EQ(model.links.back().segment, 6);
  EXPECT_NEAR(model.inertials[2].mass, 12.93, 1e-12);
  EXPECT_NEAR(model.inertials[6].mass, 0.202, 1e-12);
  EXPECT_EQ(model.joints[0].velocity_limit, 2.0944);
  EXPECT_EQ(model.joints[2].effort_limit, 150.0);
}

}  // namespace
}  // namespace gpsplace::sim
