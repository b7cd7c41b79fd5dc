#pragma once
// The GMM dynamics prior of one condition (paper eq. 2; Levine & Abbeel style): a bounded
// buffer of recent trajectories' transition tuples y = (x_t, u_t, x_{t+1}), all time steps
// pooled, and a Gaussian mixture fitted to them. Per time step the prior is evaluated on that
// step's sample tuples as normal-inverse-Wishart (NIW) parameters.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gmm.hpp"
#include "sample_batch.hpp"
#include "status.hpp"

namespace gpsplace::gps {

struct DynamicsPriorGmmConfig {
  int max_samples = 20;              // trajectories kept in the buffer; the oldest go first
  int min_samples_per_cluster = 40;  // K = clamp(⌊tuples / this⌋, 2, max_clusters)
  int max_clusters = 20;
  double strength = 1.0;             // pseudo-count of the prior, in samples (m = n0)
  GmmFitConfig gmm;
};

struct DynamicsPriorGmm {
  DynamicsPriorGmmConfig config;
  int dX = 0;
  int dU = 0;
  // One entry per buffered trajectory, oldest first: (T−1)×(dX+dU+dX), row t = (x_t, u_t, x_{t+1}).
  std::vector<Eigen::MatrixXd> buffered_tuples;
  Gmm gmm;
  bool fitted = false;
  GmmFitReport last_fit;  // iterations and objective trace of the latest refit, for logs
};

// NIW prior over the joint Gaussian N(μ, Σ) of D-vectors, in the convention of
// dynamics_fit.hpp: μ | Σ ~ N(mu0, Σ/m), Σ ~ IW(Phi, n0), posterior after N points with
// mean ȳ and (1/N-normalised) scatter S:
//     μ_N = (m mu0 + N ȳ)/(m + N),
//     Σ_N = (Phi + N S + (N m/(N + m)) (ȳ − mu0)(ȳ − mu0)ᵀ) / (N + n0).
struct NiwPrior {
  Eigen::VectorXd mu0;  // D
  Eigen::MatrixXd Phi;  // D×D, = n0 · (mixture covariance)
  double m = 0.0;       // pseudo-count on the mean
  double n0 = 0.0;      // pseudo-count on the covariance
};

// An empty prior for state dim dX and action dim dU.
DynamicsPriorGmm make_dynamics_prior(const DynamicsPriorGmmConfig& config, int dX, int dU);

// Appends the batch's trajectories to the buffer (dropping the oldest beyond max_samples) and
// refits the mixture, warm-started from the previous fit when K is unchanged, else seeded by
// `seed`. kInvalidInput if the batch is invalid, T < 2 or dims disagree with the prior.
Status update_dynamics_prior(const SampleBatch& batch, std::uint64_t seed, DynamicsPriorGmm* prior);

// The prior for one time step from that step's tuples (rows of `tuples`, n×D): mixture
// weights w_k = mean over the rows of the responsibilities p(k | y_i), mu0 and the mixture
// covariance Σ_mix from gmm_mixture_moments, m = n0 = strength, Phi = n0 · Σ_mix.
// (The public GPS code uses n0 = strength·(N_buffer − D − 2)/N_buffer, which goes negative
// for small buffers; here n0 = strength so the prior always counts as `strength` samples.)
Status evaluate_dynamics_prior(const DynamicsPriorGmm& prior, const Eigen::MatrixXd& tuples,
                               NiwPrior* out);

// The number of clusters update_dynamics_prior fits for `tuple_count` buffered tuples.
int prior_cluster_count(const DynamicsPriorGmmConfig& config, int tuple_count);

}  // namespace gpsplace::gps
