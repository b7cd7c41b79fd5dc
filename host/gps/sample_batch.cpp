#include "sample_batch.hpp"

namespace gpsplace::gps {

bool is_valid_batch(const SampleBatch& batch) {
  if (batch.X.empty() || batch.X.size() != batch.U.size()) return false;
  const Eigen::Index T = batch.X[0].rows();
  const Eigen::Index dX = batch.X[0].cols();
  const Eigen::Index dU = batch.U[0].cols();
  if (T < 1 || dX < 1 || dU < 1) return false;
  for (std::size_t n = 0; n < batch.X.size(); ++n) {
    if (batch.X[n].rows() != T || batch.X[n].cols() != dX) return false;
    if (batch.U[n].rows() != T || batch.U[n].cols() != dU) return false;
    if (!batch.X[n].allFinite() || !batch.U[n].allFinite()) return false;
  }
  return true;
}

}  // namespace gpsplace::gps
