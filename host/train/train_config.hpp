#pragma once
// The trainer's configuration: the plant and task (sim/), the paper's cost (eqs. 7–9), the
// dynamics fit (eq. 2), the KL-constrained trajectory step (eqs. 3–5), the initial controller
// and the sampling schedule. Loaded from YAML (host/configs/*.yaml); see README "Configs".
#include <cstdint>
#include <string>

#include "gps/dynamics_fit.hpp"
#include "gps/dynamics_prior_gmm.hpp"
#include "gps/step_adjust.hpp"
#include "gps/time_weights.hpp"
#include "gps/traj_opt_kl.hpp"
#include "sim/scene_config.hpp"

namespace gpsplace::host {

struct CostSettings {
  double alpha1 = 10.0;   // 1/m², eq. 7
  double alpha2 = 0.1;    // eq. 7
  double rho = 1e-5;      // m², eq. 7
  gps::TimeWeightMode weights = gps::TimeWeightMode::kPaper;  // eq. 8 (or linear, constant)
  double final_weight = 10.0;  // ω̃_T, eq. 9
  double action_weight = 0.0;  // w_u of ½ w_u ‖u‖² (1/rad²); off as in the paper
  // cost.approach (beyond the paper; off when steps = 0): the states x_1 … x_steps also pay
  // weight·[α1 d² + α2 log(ρ + d²)] towards the targets raised by `height` along the base z
  // axis (gps/cost_placement.hpp), so that the object comes over the fixture before it goes in.
  double approach_height = 0.0;  // m
  int approach_steps = 0;        // 0 … T
  double approach_weight = 1.0;
};

struct InitSettings {
  double var = 4e-4;            // rad², variance of each joint increment (σ = 0.02 rad)
  double stiffness = 1.0;       // see gps/init_controller.hpp
  double stiffness_vel = 0.5;
  double action_cost = 1.0;
};

struct TrainConfig {
  std::string source_file;       // the YAML file this came from ("" for built-in defaults)
  // `policy:` lg (linear-Gaussian controllers, lg_trainer.hpp) or cnn (the CNN policy trained by
  // BADMM, badmm_trainer.hpp; its `cnn:`, `badmm:` and `sampling:` sections: cnn_train_config.hpp).
  std::string policy = "lg";
  sim::PlantConfig plant;
  sim::TaskConfig task;
  int iterations = 10;
  int samples_per_condition = 5;   // N noisy samples per condition per iteration
  uint64_t seed = 1;
  int threads = 2;                 // conditions sampled and optimised in parallel
  double max_increment = 0.1;      // rad per control step, the blob's safety limit
  CostSettings cost;
  InitSettings init;
  bool use_gmm_prior = true;
  gps::DynamicsPriorGmmConfig prior;
  gps::DynamicsFitConfig fit;
  gps::KlTrajOptConfig traj_opt;
  gps::StepAdjustConfig step;
  double initial_step_mult = 1.0;
};

// Reads a config file; throws ConfigError naming the file and key on any bad or unknown key,
// or sim's ModelError/ConfigError for the plant and task sections.
TrainConfig load_train_config(const std::string& path);

// The defaults for a task ("peg", "book", "hanger"); throws ConfigError for another name.
TrainConfig default_train_config(const std::string& task);

}  // namespace gpsplace::host
