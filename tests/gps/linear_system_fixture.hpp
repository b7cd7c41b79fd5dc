#pragma once
// Random linear-Gaussian systems, quadratic costs and Monte-Carlo rollouts for the GPS tests.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "gps/linear_gaussian_dynamics.hpp"
#include "gps/linear_gaussian_policy.hpp"
#include "gps/quadratic_cost.hpp"
#include "gps/sample_batch.hpp"

namespace gpsplace::gps::testing {

inline Eigen::MatrixXd random_matrix(int rows, int cols, std::mt19937_64& rng, double scale = 1.0) {
  std::normal_distribution<double> n(0.0, scale);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = n(rng);
  }
  return m;
}

// A random symmetric positive-definite matrix with eigenvalues ≥ floor.
inline Eigen::MatrixXd random_spd(int n, std::mt19937_64& rng, double scale = 1.0, double floor = 0.1) {
  const Eigen::MatrixXd a = random_matrix(n, n, rng, scale);
  Eigen::MatrixXd s = a * a.transpose() / n;
  s.diagonal().array() += floor;
  return s;
}

inline Eigen::VectorXd standard_normal(int n, std::mt19937_64& rng) {
  return random_matrix(n, 1, rng, 1.0);
}

// Time-invariant x' = A x + B u + c + w, w ~ N(0, W), with a mildly stable A.
inline LinearGaussianDynamics random_dynamics(int T, int dX, int dU, std::mt19937_64& rng,
                                              double noise = 0.05) {
  LinearGaussianDynamics d;
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(dX, dX) + random_matrix(dX, dX, rng, 0.15);
  const Eigen::MatrixXd B = random_matrix(dX, dU, rng, 0.5);
  Eigen::MatrixXd F(dX, dX + dU);
  F << A, B;
  const Eigen::VectorXd c = random_matrix(dX, 1, rng, 0.1);
  const Eigen::MatrixXd W = noise * noise * random_spd(dX, rng, 1.0, 0.5);
  d.Fm.assign(T, F);
  d.fv.assign(T, c);
  d.dyn_covar.assign(T, W);
  d.x0mu = random_matrix(dX, 1, rng, 1.0);
  d.x0sigma = 0.01 * random_spd(dX, rng, 1.0, 0.5);
  return d;
}

// Convex quadratic cost: Cm SPD, random linear term.
inline QuadraticCost random_convex_cost(int T, int dX, int dU, std::mt19937_64& rng) {
  QuadraticCost c;
  for (int t = 0; t < T; ++t) {
    c.Cm.push_back(random_spd(dX + dU, rng, 1.0, 0.2));
    c.cv.push_back(random_matrix(dX + dU, 1, rng, 0.5));
  }
  c.cc = Eigen::VectorXd::Zero(T);
  return c;
}

// Draws from N(mean, cov) using a Cholesky factor.
inline Eigen::VectorXd draw_gaussian(const Eigen::VectorXd& mean, const Eigen::MatrixXd& chol_lower,
                                     std::mt19937_64& rng) {
  return mean + chol_lower * standard_normal(static_cast<int>(mean.size()), rng);
}

// Rolls out `policy` on `dynamics` M times; X[n], U[n] as in SampleBatch.
inline SampleBatch rollouts(const LinearGaussianDynamics& dynamics, const LinearGaussianPolicy& policy,
                            int M, std::mt19937_64& rng) {
  const int T = static_cast<int>(dynamics.Fm.size());
  const int dX = static_cast<int>(dynamics.x0mu.size());
  const int dU = static_cast<int>(policy.k[0].size());
  const Eigen::MatrixXd L0 = dynamics.x0sigma.llt().matrixL();
  std::vector<Eigen::MatrixXd> Lw;
  for (const Eigen::MatrixXd& W : dynamics.dyn_covar) {
    Eigen::MatrixXd Wr = W;
    Wr.diagonal().array() += 1e-300;  // lets a zero (noise-free) covariance factorise
    Lw.push_back(Wr.llt().matrixL());
  }
  SampleBatch batch;
  for (int n = 0; n < M; ++n) {
    Eigen::MatrixXd X(T, dX), U(T, dU);
    Eigen::VectorXd x = draw_gaussian(dynamics.x0mu, L0, rng);
    for (int t = 0; t < T; ++t) {
      const Eigen::VectorXd u = draw_gaussian(policy.K[t] * x + policy.k[t], policy.chol_pol_covar[t], rng);
      X.row(t) = x.transpose();
      U.row(t) = u.transpose();
      Eigen::VectorXd xu(dX + dU);
      xu << x, u;
      x = draw_gaussian(dynamics.Fm[t] * xu + dynamics.fv[t], Lw[t], rng);
    }
    batch.X.push_back(X);
    batch.U.push_back(U);
  }
  return batch;
}

// A policy with random gains and the given covariance at every step.
inline LinearGaussianPolicy random_policy(int T, int dX, int dU, std::mt19937_64& rng, double gain_scale,
                                          double variance) {
  LinearGaussianPolicy p = make_policy(T, dX, dU);
  for (int t = 0; t < T; ++t) {
    p.K[t] = random_matrix(dU, dX, rng, gain_scale);
    p.k[t] = random_matrix(dU, 1, rng, gain_scale);
    set_policy_covariance(t, variance * Eigen::MatrixXd::Identity(dU, dU), &p);
  }
  return p;
}

}  // namespace gpsplace::gps::testing
