#pragma once
// Trajectory samples of one condition, as the trainer collects them from rollouts.
#include <vector>

#include <Eigen/Core>

namespace gpsplace::gps {

// N sampled trajectories of length T. X[n] is T×dX (row t is the state x_t), U[n] is T×dU
// (row t is the action u_t applied at x_t). Every X[n] has the same shape, every U[n] too.
struct SampleBatch {
  std::vector<Eigen::MatrixXd> X;
  std::vector<Eigen::MatrixXd> U;
};

inline int sample_count(const SampleBatch& batch) { return static_cast<int>(batch.X.size()); }
inline int horizon(const SampleBatch& batch) {
  return batch.X.empty() ? 0 : static_cast<int>(batch.X[0].rows());
}
inline int state_dim(const SampleBatch& batch) {
  return batch.X.empty() ? 0 : static_cast<int>(batch.X[0].cols());
}
inline int action_dim(const SampleBatch& batch) {
  return batch.U.empty() ? 0 : static_cast<int>(batch.U[0].cols());
}

// True if the batch is non-empty, X and U have the same count, every entry has the same
// shape (T ≥ 1, dX ≥ 1, dU ≥ 1) and every value is finite.
bool is_valid_batch(const SampleBatch& batch);

}  // namespace gpsplace::gps
