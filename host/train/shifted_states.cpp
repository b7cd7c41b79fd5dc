#include "train/shifted_states.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/QR>

#include "gpsplace/state.hpp"
#include "sim/image.hpp"
#include "sim/point_ik.hpp"
#include "train/perturbed_states.hpp"
#include "train/rollout.hpp"

namespace gpsplace::host {

Eigen::MatrixXd object_point_jacobian(const sim::Plant& plant, const Eigen::VectorXd& q) {
  const int n = plant.dofs();
  const size_t P = plant.object_points_in_flange().size();
  Eigen::MatrixXd jac(static_cast<Eigen::Index>(3 * P), n);
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    unit.setZero();
    unit[j] = 1.0;
    const sim::Observation o = plant.observe_at(q, unit);
    for (size_t k = 0; k < P; ++k) jac.block<3, 1>(static_cast<Eigen::Index>(3 * k), j) = o.point_vels[k];
  }
  return jac;
}

ShiftedStates shift_visited_states(sim::Plant& plant, const StateLayoutView& layout, const ObservationLog& visited,
                                   const Eigen::MatrixXd& visited_X, int T, const TargetPositionBox& box,
                                   const Eigen::Vector3d& episode_target, double attitude_rad, int copies,
                                   uint64_t seed) {
  const int n = plant.dofs();
  const sim::CameraConfig& cam = plant.plant_config().camera;
  const int dX = static_cast<int>(layout.state_dim);
  const int J = visited.joint_dim;
  const int J_x = J - (visited.phase_input ? 1 : 0);
  if (!observation_log_fits(plant, layout, visited, T) || visited_X.rows() != T || visited_X.cols() != dX) {
    throw std::invalid_argument("shifted states: the episode (" + std::to_string(visited.width) + "x" +
                                std::to_string(visited.height) + " images, " + std::to_string(visited.joint_dim) +
                                " state values, " + std::to_string(visited_X.rows()) + " x " +
                                std::to_string(visited_X.cols()) + " states) does not match the plant's camera "
                                "and arm or T = " + std::to_string(T));
  }
  if (copies < 0) throw std::invalid_argument("shifted states: the number of copies must be >= 0");
  if (box.outputs() == 0) throw std::invalid_argument("shifted states: the targets' box has no labelled axis");

  ShiftedStates out;
  out.source_X.setZero(0, dX);
  out.X.setZero(0, dX);
  out.observations.width = cam.width;
  out.observations.height = cam.height;
  out.observations.channels = 3;
  out.observations.joint_dim = J;
  out.observations.phase_input = visited.phase_input;
  std::vector<Eigen::VectorXd> source_rows, rows;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const sim::ChainModel& model = plant.model();
  const int tip = sim::find_link(model, model.tip_link);
  const Eigen::VectorXd lower = plant.joint_lower(), upper = plant.joint_upper();
  constexpr double kReachResidualM = 1e-3;  // m: q' must hold the object where it is asked to
  std::vector<float> x(static_cast<size_t>(dX));
  SensorFrame frame;
  sim::Image image;
  Eigen::VectorXd q(n), qd(n);
  for (int c = 0; c < copies; ++c) {
    Eigen::Vector3d target = box.centre;
    for (int a : box.axes) target[a] += (box.half_range[a] + box.margin) * unit(rng);
    const Eigen::Vector3d shift = target - episode_target;
    out.targets.push_back(target);
    plant.reset_to_target(target, attitude_rad, seed + static_cast<uint64_t>(c));
    Eigen::VectorXd warm;  // the previous step's q' (IK starts there: the copy stays on one branch)
    for (int t = 0; t < T; ++t) {
      const float* info = visited.joint_info.data() + static_cast<size_t>(t) * J;
      for (int j = 0; j < n; ++j) {
        q[j] = info[j];
        qd[j] = info[n + j];
      }
      std::vector<Eigen::Vector3d> goal = plant.observe_at(q, Eigen::VectorXd::Zero(n)).points;
      for (Eigen::Vector3d& g : goal) g += shift;
      const sim::PointIkResult moved =
          sim::solve_point_ik(model, tip, warm.size() == n ? warm : q, plant.object_points_in_flange(), goal);
      bool reachable = moved.mean_residual_m < kReachResidualM;
      for (int j = 0; j < n && reachable; ++j) reachable = moved.q[j] >= lower[j] && moved.q[j] <= upper[j];
      if (!reachable) continue;
      warm = moved.q;
      const Eigen::MatrixXd jac_from = object_point_jacobian(plant, q);
      const Eigen::MatrixXd jac_to = object_point_jacobian(plant, moved.q);
      const Eigen::MatrixXd A = jac_to.colPivHouseholderQr().solve(jac_from);
      const Eigen::VectorXd qd_moved = A * qd;
      fill_sensor_frame(plant.observe_at(moved.q, qd_moved), &frame);
      build_state(layout, frame, x.data());
      Eigen::VectorXd row(dX);
      for (int i = 0; i < dX; ++i) row[i] = x[static_cast<size_t>(i)];
      rows.push_back(row);
      source_rows.push_back(visited_X.row(t).transpose());
      out.action_map.push_back(A);
      plant.render_at(moved.q, image);
      out.observations.images.insert(out.observations.images.end(), image.rgb.begin(), image.rgb.end());
      out.observations.joint_info.insert(out.observations.joint_info.end(), x.begin(), x.begin() + J_x);
      if (visited.phase_input) out.observations.joint_info.push_back(info[J - 1]);
      out.time_step.push_back(t);
      out.copy.push_back(c);
    }
  }
  out.X.resize(static_cast<Eigen::Index>(rows.size()), dX);
  out.source_X.resize(static_cast<Eigen::Index>(rows.size()), dX);
  for (size_t i = 0; i < rows.size(); ++i) {
    out.X.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    out.source_X.row(static_cast<Eigen::Index>(i)) = source_rows[i].transpose();
  }
  return out;
}

}  // namespace gpsplace::host
