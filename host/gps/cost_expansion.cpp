#include "cost_expansion.hpp"

namespace gpsplace::gps {

Status expand_cost_about_samples(const SampleBatch& batch,
                                 const std::vector<CostDerivatives>& per_sample,
                                 QuadraticCost* out, Eigen::VectorXd* mean_sample_cost) {
  if (out == nullptr || !is_valid_batch(batch) ||
      per_sample.size() != static_cast<std::size_t>(sample_count(batch))) {
    return Status::kInvalidInput;
  }
  const int N = sample_count(batch);
  const int T = horizon(batch);
  const int dX = state_dim(batch);
  const int dU = action_dim(batch);
  const int dY = dX + dU;
  for (const CostDerivatives& c : per_sample) {
    if (c.l.size() != T || c.lx.rows() != T || c.lx.cols() != dX || c.lu.rows() != T ||
        c.lu.cols() != dU || static_cast<int>(c.lxx.size()) != T ||
        static_cast<int>(c.luu.size()) != T || static_cast<int>(c.lux.size()) != T) {
      return Status::kInvalidInput;
    }
  }
  out->Cm.assign(T, Eigen::MatrixXd::Zero(dY, dY));
  out->cv.assign(T, Eigen::VectorXd::Zero(dY));
  out->cc = Eigen::VectorXd::Zero(T);
  Eigen::VectorXd mean_l = Eigen::VectorXd::Zero(T);
  const double inv_n = 1.0 / static_cast<double>(N);
  Eigen::MatrixXd H(dY, dY);
  Eigen::VectorXd g(dY), yhat(dY);
  for (int n = 0; n < N; ++n) {
    const CostDerivatives& c = per_sample[n];
    for (int t = 0; t < T; ++t) {
      H << c.lxx[t], c.lux[t].transpose(), c.lux[t], c.luu[t];
      g << c.lx.row(t).transpose(), c.lu.row(t).transpose();
      yhat << batch.X[n].row(t).transpose(), batch.U[n].row(t).transpose();
      const Eigen::VectorXd Hy = H * yhat;
      out->Cm[t] += inv_n * H;
      out->cv[t] += inv_n * (g - Hy);
      out->cc(t) += inv_n * (c.l(t) - g.dot(yhat) + 0.5 * yhat.dot(Hy));
      mean_l(t) += inv_n * c.l(t);
    }
  }
  for (Eigen::MatrixXd& m : out->Cm) m = 0.5 * (m + m.transpose());
  if (mean_sample_cost != nullptr) *mean_sample_cost = mean_l;
  return Status::kOk;
}

}  // namespace gpsplace::gps
