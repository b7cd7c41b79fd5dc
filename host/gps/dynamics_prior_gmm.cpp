#include "dynamics_prior_gmm.hpp"

#include <algorithm>

namespace gpsplace::gps {

DynamicsPriorGmm make_dynamics_prior(const DynamicsPriorGmmConfig& config, int dX, int dU) {
  DynamicsPriorGmm prior;
  prior.config = config;
  prior.dX = dX;
  prior.dU = dU;
  return prior;
}

int prior_cluster_count(const DynamicsPriorGmmConfig& config, int tuple_count) {
  const int by_count = tuple_count / std::max(1, config.min_samples_per_cluster);
  return std::max(2, std::min(config.max_clusters, by_count));
}

Status update_dynamics_prior(const SampleBatch& batch, std::uint64_t seed, DynamicsPriorGmm* prior) {
  if (prior == nullptr || !is_valid_batch(batch) || horizon(batch) < 2 ||
      state_dim(batch) != prior->dX || action_dim(batch) != prior->dU ||
      prior->config.max_samples < 1) {
    return Status::kInvalidInput;
  }
  const int T = horizon(batch);
  const int dX = prior->dX;
  const int dU = prior->dU;
  const int D = dX + dU + dX;
  for (int n = 0; n < sample_count(batch); ++n) {
    Eigen::MatrixXd tuples(T - 1, D);
    tuples << batch.X[n].topRows(T - 1), batch.U[n].topRows(T - 1), batch.X[n].bottomRows(T - 1);
    prior->buffered_tuples.push_back(std::move(tuples));
  }
  const std::size_t keep = static_cast<std::size_t>(prior->config.max_samples);
  if (prior->buffered_tuples.size() > keep) {
    prior->buffered_tuples.erase(prior->buffered_tuples.begin(),
                                 prior->buffered_tuples.end() - static_cast<std::ptrdiff_t>(keep));
  }
  Eigen::Index rows = 0;
  for (const Eigen::MatrixXd& m : prior->buffered_tuples) rows += m.rows();
  Eigen::MatrixXd points(rows, D);
  Eigen::Index r = 0;
  for (const Eigen::MatrixXd& m : prior->buffered_tuples) {
    points.middleRows(r, m.rows()) = m;
    r += m.rows();
  }
  const int K = prior_cluster_count(prior->config, static_cast<int>(rows));
  Gmm fitted;
  const Status s = fit_gmm(points, K, prior->config.gmm, seed, &fitted, &prior->last_fit,
                           prior->fitted ? &prior->gmm : nullptr);
  if (s != Status::kOk) return s;
  prior->gmm = std::move(fitted);
  prior->fitted = true;
  return Status::kOk;
}

Status evaluate_dynamics_prior(const DynamicsPriorGmm& prior, const Eigen::MatrixXd& tuples,
                               NiwPrior* out) {
  if (out == nullptr || !prior.fitted || tuples.rows() < 1 ||
      tuples.cols() != 2 * prior.dX + prior.dU || !tuples.allFinite()) {
    return Status::kInvalidInput;
  }
  Eigen::MatrixXd resp;
  Status s = gmm_responsibilities(prior.gmm, tuples, &resp);
  if (s != Status::kOk) return s;
  const Eigen::VectorXd weights = resp.colwise().mean().transpose();
  Eigen::MatrixXd mixture_cov;
  s = gmm_mixture_moments(prior.gmm, weights / weights.sum(), &out->mu0, &mixture_cov);
  if (s != Status::kOk) return s;
  out->m = prior.config.strength;
  out->n0 = prior.config.strength;
  out->Phi = out->n0 * mixture_cov;
  return Status::kOk;
}

}  // namespace gpsplace::gps
