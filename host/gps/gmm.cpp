#include "gmm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Cholesky>

namespace gpsplace::gps {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;  // log(2π)
// A cluster with mass below this fraction of N keeps its previous parameters.
constexpr double kEmptyClusterFraction = 1e-10;
// Responsibilities below this fraction of a cluster's largest are left out of its M-step.
constexpr double kNegligibleResponsibility = 1e-12;

// Factorises every covariance; false if one is not positive definite.
bool refresh_cholesky(Gmm* gmm) { return refresh_gmm_factors(gmm) == Status::kOk; }

// −½ ψ Σ_k tr(Σ_k⁻¹), with tr(Σ⁻¹) = ‖L⁻¹‖²_F.
double covariance_penalty(const Gmm& gmm, double psi) {
  double trace_sum = 0.0;
  for (const Eigen::MatrixXd& L_inv : gmm.inverse_cholesky_lower) trace_sum += L_inv.squaredNorm();
  return -0.5 * psi * trace_sum;
}

// Row-wise log-sum-exp of an N×K matrix, robust to −∞ entries.
Eigen::VectorXd log_sum_exp_rows(const Eigen::MatrixXd& a) {
  Eigen::VectorXd out(a.rows());
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const double m = a.row(i).maxCoeff();
    if (!std::isfinite(m)) {
      out(i) = m;
      continue;
    }
    out(i) = m + std::log((a.row(i).array() - m).exp().sum());
  }
  return out;
}

// M-step for responsibilities r (N×K). Clusters with negligible mass keep their parameters.
void maximisation_step(const Eigen::MatrixXd& points, const Eigen::MatrixXd& r, double psi,
                       Gmm* gmm) {
  const Eigen::Index N = points.rows();
  const Eigen::Index D = points.cols();
  const int K = static_cast<int>(r.cols());
  const double min_mass = kEmptyClusterFraction * static_cast<double>(N);
  Eigen::MatrixXd used(N, D);  // rows of the points a cluster keeps, then √r-scaled deviations
  Eigen::VectorXd w(N);
  for (int k = 0; k < K; ++k) {
    const double mass = r.col(k).sum();
    gmm->log_weights(k) = std::log(std::max(mass, std::numeric_limits<double>::min()) /
                                   static_cast<double>(N));
    if (mass < min_mass) continue;
    // Only points with responsibility above kNegligibleResponsibility·max enter the weighted
    // scatter (responsibilities are usually near 0 or 1, so this cuts the cost by ~K); a
    // dropped point changes S_k by less than that fraction of its own outer product.
    const double cutoff = kNegligibleResponsibility * r.col(k).maxCoeff();
    Eigen::Index n_used = 0;
    for (Eigen::Index i = 0; i < N; ++i) {
      if (r(i, k) > cutoff) {
        used.row(n_used) = points.row(i);
        w(n_used) = r(i, k);
        ++n_used;
      }
    }
    const double used_mass = w.head(n_used).sum();
    const Eigen::VectorXd mu = used.topRows(n_used).transpose() * w.head(n_used) / used_mass;
    // S_k = Σ_i r_ik d_i d_iᵀ as a symmetric rank-n update with rows √r_ik d_i.
    used.topRows(n_used).rowwise() -= mu.transpose();
    used.topRows(n_used).array().colwise() *= w.head(n_used).array().sqrt();
    Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(D, D);
    scatter.selfadjointView<Eigen::Lower>().rankUpdate(used.topRows(n_used).transpose());
    scatter = scatter.selfadjointView<Eigen::Lower>();
    scatter.diagonal().array() += psi;
    gmm->means[k] = mu;
    gmm->covariances[k] = scatter / used_mass;
  }
  // Renormalise weights so they sum to one exactly.
  const double m = gmm->log_weights.maxCoeff();
  gmm->log_weights.array() -= m + std::log((gmm->log_weights.array() - m).exp().sum());
}

// Greedy k-means++ seeding and Lloyd refinement on standardised points, then one
// hard-assignment M-step.
void initialise_kmeanspp(const Eigen::MatrixXd& points, int K, double psi, std::uint64_t seed,
                         Gmm* gmm) {
  const Eigen::Index N = points.rows();
  const Eigen::Index D = points.cols();
  const Eigen::RowVectorXd mean = points.colwise().mean();
  Eigen::RowVectorXd scale =
      ((points.rowwise() - mean).colwise().squaredNorm() / static_cast<double>(N)).cwiseSqrt();
  for (Eigen::Index j = 0; j < D; ++j) {
    if (!(scale(j) > 0.0)) scale(j) = 1.0;
  }
  const Eigen::MatrixXd z = (points.rowwise() - mean).array().rowwise() / scale.array();

  // Greedy k-means++: each new seed is the best (lowest potential Σ_i min_c ‖z_i − z_c‖²) of
  // 2 + ⌊ln K⌋ candidates drawn with probability ∝ squared distance to the nearest seed.
  std::mt19937_64 rng(seed);
  const int candidates = 2 + static_cast<int>(std::log(static_cast<double>(K)));
  std::vector<Eigen::Index> centres;
  centres.push_back(std::uniform_int_distribution<Eigen::Index>(0, N - 1)(rng));
  // ‖z_i − z_c‖² = ‖z_i‖² − 2 z_i·z_c + ‖z_c‖², as a matrix-vector product (no N×D temporary).
  const Eigen::VectorXd z_sq = z.rowwise().squaredNorm();
  auto squared_distances_to = [&z, &z_sq](Eigen::Index c) -> Eigen::VectorXd {
    Eigen::VectorXd d = z_sq.array() + z_sq(c);
    d.noalias() -= 2.0 * (z * z.row(c).transpose());
    return d.cwiseMax(0.0);
  };
  Eigen::VectorXd nearest = squared_distances_to(centres[0]);
  while (static_cast<int>(centres.size()) < K) {
    const double total = nearest.sum();
    Eigen::Index best_pick = 0;
    Eigen::VectorXd best_nearest;
    double best_potential = std::numeric_limits<double>::infinity();
    for (int c = 0; c < candidates; ++c) {
      Eigen::Index pick = 0;
      if (total > 0.0) {
        double u = std::uniform_real_distribution<double>(0.0, total)(rng);
        for (pick = 0; pick < N - 1; ++pick) {
          u -= nearest(pick);
          if (u < 0.0) break;
        }
      } else {
        pick = std::uniform_int_distribution<Eigen::Index>(0, N - 1)(rng);
      }
      Eigen::VectorXd candidate_nearest = nearest.cwiseMin(squared_distances_to(pick));
      const double potential = candidate_nearest.sum();
      if (potential < best_potential) {
        best_potential = potential;
        best_pick = pick;
        best_nearest = std::move(candidate_nearest);
      }
    }
    centres.push_back(best_pick);
    nearest = std::move(best_nearest);
  }

  // A few Lloyd iterations on the standardised points refine the seeds into centroids.
  constexpr int kLloydIterations = 10;
  Eigen::MatrixXd centroids(K, D);
  for (int k = 0; k < K; ++k) centroids.row(k) = z.row(centres[k]);
  std::vector<int> label(static_cast<std::size_t>(N), -1);
  for (int it = 0; it < kLloydIterations; ++it) {
    bool changed = false;
    for (Eigen::Index i = 0; i < N; ++i) {
      Eigen::Index best = 0;
      (centroids.rowwise() - z.row(i)).rowwise().squaredNorm().minCoeff(&best);
      if (label[i] != static_cast<int>(best)) {
        label[i] = static_cast<int>(best);
        changed = true;
      }
    }
    if (!changed) break;
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(K, D);
    Eigen::VectorXd counts = Eigen::VectorXd::Zero(K);
    for (Eigen::Index i = 0; i < N; ++i) {
      sums.row(label[i]) += z.row(i);
      counts(label[i]) += 1.0;
    }
    for (int k = 0; k < K; ++k) {
      if (counts(k) > 0.0) centroids.row(k) = sums.row(k) / counts(k);
    }
  }

  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(N, K);
  for (Eigen::Index i = 0; i < N; ++i) r(i, label[i]) = 1.0;
  // Defaults for a cluster that attracted no points (duplicate points): its seed with the
  // pooled per-dimension variance.
  const Eigen::VectorXd pooled_var = (scale.array().square() + psi).matrix().transpose();
  gmm->log_weights = Eigen::VectorXd::Zero(K);
  gmm->means.assign(K, Eigen::VectorXd::Zero(D));
  gmm->covariances.assign(K, Eigen::MatrixXd::Zero(D, D));
  for (int k = 0; k < K; ++k) {
    gmm->means[k] = points.row(centres[k]).transpose();
    gmm->covariances[k] = pooled_var.asDiagonal();
  }
  maximisation_step(points, r, psi, gmm);
}

}  // namespace

Status refresh_gmm_factors(Gmm* gmm) {
  if (gmm == nullptr) return Status::kInvalidInput;
  const int K = cluster_count(*gmm);
  if (static_cast<int>(gmm->covariances.size()) != K) return Status::kInvalidInput;
  gmm->cholesky_lower.resize(K);
  gmm->inverse_cholesky_lower.resize(K);
  for (int k = 0; k < K; ++k) {
    Eigen::MatrixXd& S = gmm->covariances[k];
    S = 0.5 * (S + S.transpose());
    Eigen::LLT<Eigen::MatrixXd> llt(S);
    if (llt.info() != Eigen::Success) return Status::kNotPositiveDefinite;
    gmm->cholesky_lower[k] = llt.matrixL();
    Eigen::MatrixXd L_inv = Eigen::MatrixXd::Identity(S.rows(), S.cols());
    gmm->cholesky_lower[k].triangularView<Eigen::Lower>().solveInPlace(L_inv);
    gmm->inverse_cholesky_lower[k] = std::move(L_inv);
  }
  return Status::kOk;
}

Status gmm_log_joint(const Gmm& gmm, const Eigen::MatrixXd& points, Eigen::MatrixXd* log_joint) {
  const int K = cluster_count(gmm);
  const int D = point_dim(gmm);
  if (K < 1 || points.cols() != D || static_cast<int>(gmm.cholesky_lower.size()) != K ||
      static_cast<int>(gmm.inverse_cholesky_lower.size()) != K ||
      gmm.log_weights.size() != K || log_joint == nullptr) {
    return Status::kInvalidInput;
  }
  log_joint->resize(points.rows(), K);
  // N×D work buffers allocated once: fresh large temporaries per cluster cost more in page
  // faults than the arithmetic.
  Eigen::MatrixXd centred(points.rows(), D);
  Eigen::MatrixXd z(points.rows(), D);
  for (int k = 0; k < K; ++k) {
    // Mahalanobis terms ‖L⁻¹(x_i − μ_k)‖² as one matrix product over all points, which runs
    // faster than a triangular solve with N right-hand sides.
    const Eigen::MatrixXd& L = gmm.cholesky_lower[k];
    const Eigen::MatrixXd& L_inv = gmm.inverse_cholesky_lower[k];
    centred = points.rowwise() - gmm.means[k].transpose();
    z.noalias() = centred * L_inv.transpose();
    const double log_det = 2.0 * L.diagonal().array().log().sum();
    log_joint->col(k) =
        -0.5 * (z.rowwise().squaredNorm().array() + D * kLog2Pi + log_det) + gmm.log_weights(k);
  }
  return Status::kOk;
}

Status gmm_responsibilities(const Gmm& gmm, const Eigen::MatrixXd& points,
                            Eigen::MatrixXd* responsibilities, Eigen::VectorXd* log_marginal) {
  if (responsibilities == nullptr) return Status::kInvalidInput;
  Eigen::MatrixXd log_joint;
  const Status s = gmm_log_joint(gmm, points, &log_joint);
  if (s != Status::kOk) return s;
  const Eigen::VectorXd lse = log_sum_exp_rows(log_joint);
  if (!lse.allFinite()) return Status::kDegenerateFit;
  *responsibilities = (log_joint.colwise() - lse).array().exp();
  if (log_marginal != nullptr) *log_marginal = lse;
  return Status::kOk;
}

Status gmm_mixture_moments(const Gmm& gmm, const Eigen::VectorXd& weights, Eigen::VectorXd* mean,
                           Eigen::MatrixXd* covariance) {
  const int K = cluster_count(gmm);
  if (K < 1 || weights.size() != K || mean == nullptr || covariance == nullptr ||
      !weights.allFinite() || (weights.array() < 0.0).any()) {
    return Status::kInvalidInput;
  }
  const int D = point_dim(gmm);
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(D);
  for (int k = 0; k < K; ++k) mu += weights(k) * gmm.means[k];
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(D, D);
  for (int k = 0; k < K; ++k) {
    const Eigen::VectorXd d = gmm.means[k] - mu;
    sigma += weights(k) * (gmm.covariances[k] + d * d.transpose());
  }
  *mean = mu;
  *covariance = 0.5 * (sigma + sigma.transpose());
  return Status::kOk;
}

Status fit_gmm(const Eigen::MatrixXd& points, int num_clusters, const GmmFitConfig& config,
               std::uint64_t seed, Gmm* gmm, GmmFitReport* report, const Gmm* warm_start) {
  if (gmm == nullptr || points.rows() < 1 || points.cols() < 1 || num_clusters < 1 ||
      !points.allFinite() || config.max_iterations < 1 || !(config.covariance_regularization > 0.0)) {
    return Status::kInvalidInput;
  }
  const Eigen::Index N = points.rows();
  const int K = static_cast<int>(std::min<Eigen::Index>(num_clusters, N));
  const double psi = config.covariance_regularization * static_cast<double>(N) / K;
  GmmFitReport local_report;
  GmmFitReport& rep = report != nullptr ? *report : local_report;
  rep = GmmFitReport{};

  if (warm_start != nullptr && cluster_count(*warm_start) == K &&
      point_dim(*warm_start) == points.cols()) {
    *gmm = *warm_start;
  } else {
    initialise_kmeanspp(points, K, psi, seed, gmm);
  }
  if (!refresh_cholesky(gmm)) return Status::kDegenerateFit;

  double previous = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd r;
  Eigen::VectorXd log_marginal;
  for (int it = 0; it < config.max_iterations; ++it) {
    const Status s = gmm_responsibilities(*gmm, points, &r, &log_marginal);
    if (s != Status::kOk) return Status::kDegenerateFit;
    const double ll = log_marginal.sum();
    const double objective = ll + covariance_penalty(*gmm, psi);
    if (!std::isfinite(objective)) return Status::kDegenerateFit;
    rep.log_likelihood_history.push_back(ll);
    rep.objective_history.push_back(objective);
    if (std::abs(objective - previous) < config.relative_tolerance * std::abs(objective)) {
      rep.converged = true;
      break;  // the parameters in force are the ones just evaluated
    }
    previous = objective;
    maximisation_step(points, r, psi, gmm);
    if (!refresh_cholesky(gmm)) return Status::kDegenerateFit;
    rep.iterations = it + 1;
  }
  return Status::kOk;
}

}  // namespace gpsplace::gps
