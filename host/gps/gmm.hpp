#pragma once
// Gaussian mixture model over D-dimensional points, fitted by expectation-maximisation.
//
// The dynamics prior (dynamics_prior_gmm.hpp) fits one over (x_t, u_t, x_{t+1}) tuples.
//
// Regularisation. Every M-step covariance is the maximiser of the expected complete-data
// log-likelihood plus a fixed inverse-Wishart-type penalty  −½ ψ tr(Σ_k⁻¹)  per cluster:
//     Σ_k = (S_k + ψ I) / n_k,     ψ = covariance_regularization · N / K,
// where S_k = Σ_i r_ik (x_i − μ_k)(x_i − μ_k)ᵀ and n_k = Σ_i r_ik. The added term sits on
// the diagonal only, and for a cluster of average size (n_k = N/K) it is exactly
// covariance_regularization · I. Because the penalty is a fixed function of the parameters,
// EM is monotone in the penalised objective
//     J(θ) = Σ_i log Σ_k π_k N(x_i | μ_k, Σ_k) − ½ ψ Σ_k tr(Σ_k⁻¹),
// which the fit records per iteration (see GmmFitReport). A cluster whose mass n_k falls
// below 1e-10·N keeps its previous mean and covariance (a generalised-EM step that cannot
// decrease J) and its weight goes to that tiny mass. For speed the M-step of cluster k skips
// points whose responsibility is below 1e-12 of the cluster's largest (a deliberate
// approximation whose effect on μ_k, Σ_k is below that relative size).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "status.hpp"

namespace gpsplace::gps {

struct Gmm {
  Eigen::VectorXd log_weights;                // K: log π_k, log-sum-exp = 0
  std::vector<Eigen::VectorXd> means;         // K entries of D
  std::vector<Eigen::MatrixXd> covariances;   // K entries of D×D, symmetric positive definite
  std::vector<Eigen::MatrixXd> cholesky_lower;  // K entries: L_k with Σ_k = L_k L_kᵀ
  std::vector<Eigen::MatrixXd> inverse_cholesky_lower;  // K entries: L_k⁻¹ (lower triangular)
};

// Recomputes cholesky_lower and inverse_cholesky_lower from the covariances (symmetrising
// them); needed after building or editing a Gmm by hand. kNotPositiveDefinite if a
// covariance cannot be factorised.
Status refresh_gmm_factors(Gmm* gmm);

inline int cluster_count(const Gmm& gmm) { return static_cast<int>(gmm.means.size()); }
inline int point_dim(const Gmm& gmm) {
  return gmm.means.empty() ? 0 : static_cast<int>(gmm.means[0].size());
}

struct GmmFitConfig {
  int max_iterations = 100;
  // Stop when |J_i − J_{i−1}| < relative_tolerance · |J_i|.
  double relative_tolerance = 1e-5;
  // Diagonal covariance floor for an average-sized cluster, in squared data units.
  double covariance_regularization = 1e-6;
};

struct GmmFitReport {
  int iterations = 0;        // EM iterations run (E-step + M-step pairs)
  bool converged = false;    // the relative tolerance was met before max_iterations
  // Per E-step: the penalised objective J and the plain data log-likelihood, both summed over
  // the points, for the parameters in force at that E-step.
  std::vector<double> objective_history;
  std::vector<double> log_likelihood_history;
};

// Fits K clusters to the rows of `points` (N×D, N ≥ 1). Initialisation, on per-dimension
// standardised points: greedy k-means++ seeding with a std::mt19937_64 seeded by `seed`, up to
// 10 Lloyd iterations, hard assignment, one M-step — so the fit is a deterministic function
// of (points, K, config, seed). If `warm_start` has K clusters of dimension D it is used instead of the
// seeding. K is clipped to N. Returns kInvalidInput for empty/non-finite points or K < 1,
// kDegenerateFit if a covariance loses positive definiteness or the objective becomes
// non-finite; on failure *gmm is unspecified.
Status fit_gmm(const Eigen::MatrixXd& points, int num_clusters, const GmmFitConfig& config,
               std::uint64_t seed, Gmm* gmm, GmmFitReport* report,
               const Gmm* warm_start = nullptr);

// log π_k + log N(x_i | μ_k, Σ_k) for every point i (row) and cluster k (column): N×K.
Status gmm_log_joint(const Gmm& gmm, const Eigen::MatrixXd& points, Eigen::MatrixXd* log_joint);

// Posterior cluster responsibilities r_ik = p(k | x_i) (N×K, rows sum to 1), computed with
// log-sum-exp; optionally log p(x_i) per point.
Status gmm_responsibilities(const Gmm& gmm, const Eigen::MatrixXd& points,
                            Eigen::MatrixXd* responsibilities,
                            Eigen::VectorXd* log_marginal = nullptr);

// Moments of the mixture Σ_k w_k N(μ_k, Σ_k) for weights w (K, non-negative, summing to 1):
//     μ = Σ_k w_k μ_k,   Σ = Σ_k w_k (Σ_k + (μ_k − μ)(μ_k − μ)ᵀ).
Status gmm_mixture_moments(const Gmm& gmm, const Eigen::VectorXd& weights, Eigen::VectorXd* mean,
                           Eigen::MatrixXd* covariance);

}  // namespace gpsplace::gps
