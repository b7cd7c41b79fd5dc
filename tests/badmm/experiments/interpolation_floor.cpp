// gpsplace_interpolation_floor: how far from an interior target a policy ends whose final joint
// angles are interpolated from the training targets' — the floor of what four vertices can teach
// by interpolation in joint space, with no feedback. For a config with the cnn_square layout:
// per condition the inserted pose q_i (the object's points at their targets, point IK from the
// start pose), then per test target p (x, y in the square) the bilinear blend
// q(p) = Σ_i w_i(p) q_i of the four vertices and the distance of the object's points from p's
// targets at q(p), by forward kinematics. Prints CSV, one row per test target:
//   x,y,z,floor_mm,ik_residual_mm
//   gpsplace_interpolation_floor --config host/configs/peg_cnn_fast_softargmax.yaml
//       --targets DIR/test_points.txt      (run_table7.sh writes it; "x, y, z" lines, # comments)
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>

#include "sim/kinematics.hpp"
#include "sim/plant.hpp"
#include "sim/point_ik.hpp"
#include "train/cnn_train_config.hpp"

namespace {

using gpsplace::sim::Plant;

struct InsertedPose {
  Eigen::VectorXd q;
  double residual_m = 0.0;
};

InsertedPose inserted_pose(Plant& plant, const Eigen::Vector3d& target, double attitude_rad) {
  plant.reset_to_target(target, attitude_rad, 1);
  const gpsplace::sim::ChainModel& model = plant.model();
  const int tip = gpsplace::sim::find_link(model, model.tip_link);
  const gpsplace::sim::PointIkResult ik = gpsplace::sim::solve_point_ik(
      model, tip, plant.start_pose(), plant.object_points_in_flange(), plant.target_points(), 200);
  return {ik.q, ik.mean_residual_m};
}

// Mean distance (m) of the object's points at joint angles q from the current target's points.
double point_distance(const Plant& plant, const Eigen::VectorXd& q) {
  const gpsplace::sim::ChainModel& model = plant.model();
  const Eigen::Isometry3d flange = gpsplace::sim::link_pose(model, q, gpsplace::sim::find_link(model, model.tip_link));
  const std::vector<Eigen::Vector3d> targets = plant.target_points();
  double sum = 0.0;
  for (size_t k = 0; k < targets.size(); ++k) sum += (flange * plant.object_points_in_flange()[k] - targets[k]).norm();
  return sum / static_cast<double>(targets.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Joint-space interpolation floor of the CNN square's interior targets"};
  std::string config_path, targets_path;
  app.add_option("--config", config_path, "a CNN training config with task.layout: cnn_square")->required();
  app.add_option("--targets", targets_path, "test targets, one \"x, y, z\" line each (m)")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    const gpsplace::host::CnnTrainConfig config = gpsplace::host::load_cnn_train_config(config_path);
    Plant plant(config.base.plant, config.base.task);
    if (plant.num_conditions() != 4) {
      std::fprintf(stderr, "gpsplace_interpolation_floor: %s has %d conditions, the square has 4\n", config_path.c_str(),
                   plant.num_conditions());
      return 2;
    }
    std::vector<gpsplace::sim::Condition> vertex(4);
    std::vector<InsertedPose> pose(4);
    for (int i = 0; i < 4; ++i) {
      vertex[i] = plant.condition(i);
      pose[i] = inserted_pose(plant, vertex[i].target, vertex[i].attitude_rad);
    }
    Eigen::Vector3d lo = vertex[0].target, hi = vertex[0].target;
    for (const auto& v : vertex) {
      lo = lo.cwiseMin(v.target);
      hi = hi.cwiseMax(v.target);
    }
    // The blend needs the corners of an x-y rectangle: one vertex at each (lo|hi, lo|hi).
    // upper_x/y: which end of each axis a vertex is at (its bilinear weight is u or 1 - u).
    std::vector<bool> upper_x(4), upper_y(4);
    int corners = 0;  // bit 2 upper_x + upper_y per vertex found at a corner
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d& t = vertex[i].target;
      upper_x[i] = t.x() > 0.5 * (lo.x() + hi.x());
      upper_y[i] = t.y() > 0.5 * (lo.y() + hi.y());
      const bool at_corner = std::fabs(t.x() - (upper_x[i] ? hi.x() : lo.x())) < 1e-9 &&
                             std::fabs(t.y() - (upper_y[i] ? hi.y() : lo.y())) < 1e-9;
      if (at_corner) corners |= 1 << (2 * upper_x[i] + upper_y[i]);
    }
    if (corners != 0xF || hi.x() - lo.x() < 1e-6 || hi.y() - lo.y() < 1e-6) {
      std::fprintf(stderr, "gpsplace_interpolation_floor: %s: the 4 targets are not the corners of an x-y rectangle\n",
                   config_path.c_str());
      return 2;
    }
    std::ifstream in(targets_path);
    if (!in) {
      std::fprintf(stderr, "gpsplace_interpolation_floor: cannot open %s\n", targets_path.c_str());
      return 2;
    }
    std::printf("x,y,z,floor_mm,ik_residual_mm\n");
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      for (char& c : line)
        if (c == ',') c = ' ';
      std::istringstream fields(line);
      Eigen::Vector3d p;
      if (!(fields >> p.x() >> p.y() >> p.z())) {
        std::fprintf(stderr, "gpsplace_interpolation_floor: %s: not \"x, y, z\": %s\n", targets_path.c_str(), line.c_str());
        return 2;
      }
      // Bilinear weights over the square's x-y extent: each vertex weighs by the product of its
      // closeness along both axes.
      const double u = (p.x() - lo.x()) / (hi.x() - lo.x()), v = (p.y() - lo.y()) / (hi.y() - lo.y());
      Eigen::VectorXd q = Eigen::VectorXd::Zero(pose[0].q.size());
      for (int i = 0; i < 4; ++i) q += (upper_x[i] ? u : 1.0 - u) * (upper_y[i] ? v : 1.0 - v) * pose[i].q;
      const InsertedPose exact = inserted_pose(plant, p, vertex[0].attitude_rad);  // also resets to p
      std::printf("%.4f,%.4f,%.4f,%.2f,%.3f\n", p.x(), p.y(), p.z(), 1e3 * point_distance(plant, q),
                  1e3 * exact.residual_m);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace_interpolation_floor: %s\n", e.what());
    return 2;
  }
  return 0;
}
