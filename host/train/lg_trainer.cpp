#include "train/lg_trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "config/yaml_section.hpp"
#include "gps/cost_expansion.hpp"
#include "gps/cost_placement.hpp"
#include "gps/dynamics_fit.hpp"
#include "gps/init_controller.hpp"
#include "gps/lqg_forward.hpp"
#include "gps/step_adjust.hpp"
#include "gps/time_weights.hpp"
#include "gps/traj_opt_kl.hpp"
#include "gpsplace/blob_view.hpp"
#include "sim/plant.hpp"
#include "train/rollout.hpp"

namespace gpsplace::host {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Per-condition learner state, carried from iteration to iteration.
struct ConditionLearner {
  int index = 0;
  gps::PlacementCostConfig cost;
  gps::LinearGaussianPolicy policy;  // the controller being sampled this iteration
  gps::DynamicsPriorGmm prior;
  double step_mult = 1.0;
  double eta = 1.0;
  // The previous iteration's fit, cost and controller, for the step adjustment.
  bool has_previous = false;
  gps::LinearGaussianDynamics previous_dynamics;
  gps::QuadraticCost previous_cost;
  gps::LinearGaussianPolicy previous_policy;
};

struct ConditionOutcome {
  ConditionIterationStats stats;
  double seconds_sampling = 0.0, seconds_dynamics = 0.0, seconds_traj_opt = 0.0;
  std::string error;
};

// Time weights over the T + 1 states x_0..x_T: the paper's t = 1..T are the states reached after
// each action (x_1..x_T); x_0 cannot be influenced and gets 0.
Eigen::VectorXd state_time_weights(const CostSettings& s, int T) {
  const Eigen::VectorXd w = gps::time_weights(s.weights, T, s.final_weight);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(T + 1);
  out.tail(T) = w;
  return out;
}

}  // namespace

double expected_total_cost(const gps::LinearGaussianDynamics& dyn, const gps::LinearGaussianPolicy& pol,
                           const gps::QuadraticCost& cost) {
  Eigen::VectorXd per_step;
  if (gps::expected_trajectory_cost(dyn, pol, cost, &per_step) != gps::Status::kOk) return NAN;
  return per_step.sum();
}

gps::PlacementCostConfig condition_cost_config(const TrainConfig& config, const DeploymentInfo& info,
                                               int condition, int T) {
  const int n = static_cast<int>(info.joint_lower.size());
  const int P = static_cast<int>(info.point_offsets.size());
  gps::PlacementCostConfig cost;
  cost.point_offsets.clear();
  for (int i = 0; i < P; ++i) cost.point_offsets.push_back(2 * n + 3 * i);
  cost.targets = info.condition_targets[condition];
  cost.alpha1 = config.cost.alpha1;
  cost.alpha2 = config.cost.alpha2;
  cost.rho = config.cost.rho;
  cost.action_weight = config.cost.action_weight;
  cost.time_weights = state_time_weights(config.cost, T);
  if (config.cost.approach_steps > 0) {
    cost.approach_offset = Eigen::Vector3d(0.0, 0.0, config.cost.approach_height);
    cost.approach_weights = Eigen::VectorXd::Zero(T + 1);  // state 0 is where the episode starts
    cost.approach_weights.segment(1, std::min(config.cost.approach_steps, T)).setConstant(config.cost.approach_weight);
  }
  return cost;
}

gps::LinearGaussianPolicy initial_condition_controller(const TrainConfig& config, const DeploymentInfo& info,
                                                       sim::Plant& plant, int condition) {
  const int T = plant.horizon();
  const int n = plant.dofs();
  const int P = static_cast<int>(info.point_offsets.size());
  const int dX = 2 * n + 6 * P;
  const int dU = n;
  // x0 as the runtime sees it at the start pose.
  plant.reset(condition, 0);
  SensorFrame frame;
  fill_sensor_frame(plant.observe(), &frame);
  gps::InitControllerConfig ic;
  ic.T = T + 1;
  ic.dU = dU;
  ic.dt = plant.control_period();
  ic.x0 = Eigen::VectorXd::Zero(dX);
  {
    const std::vector<uint8_t> probe = export_controller_blob(
        {gps::make_policy(T, dX, dU)}, T,
        DeploymentInfo{info.joint_lower, info.joint_upper, info.max_increment, info.point_offsets,
                       {info.condition_targets[condition]}, {0.0}});
    BlobView view;
    if (blob_load(probe.data(), probe.size(), &view, nullptr) != Status::kOk) {
      throw std::runtime_error("internal: the probe blob does not load");
    }
    std::vector<float> x(dX);
    build_state(view.layout, frame, x.data());
    for (int j = 0; j < dX; ++j) ic.x0[j] = x[j];
  }
  ic.q_offset = 0;
  ic.qd_offset = n;
  ic.init_var = config.init.var;
  ic.stiffness = config.init.stiffness;
  ic.stiffness_vel = config.init.stiffness_vel;
  ic.action_cost = config.init.action_cost;
  gps::LinearGaussianPolicy policy;
  if (gps::init_lqr_controller(ic, &policy) != gps::Status::kOk) {
    throw ConfigError("init: the initial controller cannot be built from these settings");
  }
  return policy;
}

std::string fit_condition_dynamics(const TrainConfig& config, const gps::SampleBatch& batch,
                                   uint64_t prior_seed, gps::DynamicsPriorGmm* prior,
                                   gps::LinearGaussianDynamics* dynamics) {
  gps::Status st = gps::Status::kOk;
  if (config.use_gmm_prior) {
    st = gps::update_dynamics_prior(batch, prior_seed, prior);
    if (st != gps::Status::kOk) return std::string("GMM prior: ") + gps::status_name(st);
  }
  st = gps::fit_dynamics(batch, config.use_gmm_prior ? prior : nullptr, config.fit, dynamics);
  if (st != gps::Status::kOk) return std::string("dynamics fit: ") + gps::status_name(st);
  return "";
}

std::string quadratise_condition_cost(const gps::PlacementCostConfig& cost_config,
                                      const gps::SampleBatch& batch, gps::QuadraticCost* cost,
                                      double* mean_cost) {
  const int N = gps::sample_count(batch);
  std::vector<gps::CostDerivatives> derivs(N);
  double cost_sum = 0.0;
  for (int s = 0; s < N; ++s) {
    const gps::Status st = gps::placement_cost_derivatives(cost_config, batch.X[s], batch.U[s], &derivs[s]);
    if (st != gps::Status::kOk) return std::string("cost: ") + gps::status_name(st);
    cost_sum += derivs[s].l.sum();
  }
  if (mean_cost != nullptr) *mean_cost = N > 0 ? cost_sum / N : 0.0;
  const gps::Status st = gps::expand_cost_about_samples(batch, derivs, cost);
  if (st != gps::Status::kOk) return std::string("cost expansion: ") + gps::status_name(st);
  return "";
}

DeploymentInfo deployment_info(const TrainConfig& config) {
  sim::Plant plant(config.plant, config.task);
  DeploymentInfo info;
  info.joint_lower = plant.joint_lower();
  info.joint_upper = plant.joint_upper();
  info.max_increment = Eigen::VectorXd::Constant(plant.dofs(), config.max_increment);
  info.point_offsets = plant.object_points_in_flange();
  for (int m = 0; m < plant.num_conditions(); ++m) {
    plant.reset(m, 0);
    info.condition_targets.push_back(plant.target_points());
    info.condition_attitudes.push_back(plant.condition(m).attitude_rad);
  }
  return info;
}

TrainResult train_lg(const TrainConfig& config, const TrainCallbacks& callbacks) {
  const DeploymentInfo info = deployment_info(config);
  const int M = static_cast<int>(info.condition_targets.size());
  const int workers = std::max(1, std::min(config.threads, M));

  // One plant per condition (ODE worlds are per thread; a plant is used by one worker at a time).
  std::vector<std::unique_ptr<sim::Plant>> plants;
  for (int m = 0; m < M; ++m) plants.push_back(std::make_unique<sim::Plant>(config.plant, config.task));
  const int T = plants[0]->horizon();
  const int n = plants[0]->dofs();
  const int P = static_cast<int>(info.point_offsets.size());
  const int dX = 2 * n + 6 * P;
  const int dU = n;

  std::vector<ConditionLearner> learners(M);
  for (int m = 0; m < M; ++m) {
    ConditionLearner& L = learners[m];
    L.index = m;
    L.cost = condition_cost_config(config, info, m, T);
    L.prior = gps::make_dynamics_prior(config.prior, dX, dU);
    L.step_mult = config.initial_step_mult;
    L.policy = initial_condition_controller(config, info, *plants[m], m);
  }

  TrainResult result;
  std::vector<gps::LinearGaussianPolicy> current(M);
  for (int m = 0; m < M; ++m) current[m] = learners[m].policy;
  result.policies = current;
  result.blob = export_controller_blob(current, T, info);

  const int N = config.samples_per_condition;
  for (int itr = 0; itr < config.iterations; ++itr) {
    if (callbacks.should_stop && callbacks.should_stop()) {
      result.stopped_early = true;
      break;
    }
    // The controllers this iteration samples, as one deployed blob.
    const std::vector<uint8_t> blob_bytes = result.blob;
    BlobView view;
    BlobError blob_error{};
    if (blob_load(blob_bytes.data(), blob_bytes.size(), &view, &blob_error) != Status::kOk) {
      result.error = std::string("iteration ") + std::to_string(itr) + ": exported blob rejected: " +
                     status_name(blob_error.status) + " at " + blob_error.field;
      break;
    }

    std::vector<ConditionOutcome> outcomes(M);
    auto run_condition = [&](int m) {
      ConditionLearner& L = learners[m];
      ConditionOutcome& out = outcomes[m];
      sim::Plant& plant = *plants[m];
      EpisodeStart start;
      start.condition = m;

      auto t0 = Clock::now();
      gps::SampleBatch batch;
      double dist_sum = 0.0;
      for (int s = 0; s < N; ++s) {
        Rollout r = run_tvlg_episode(plant, view, start, static_cast<uint32_t>(m), true,
                                     episode_seed(config.seed, itr, m, s));
        if (!r.finite) {
          out.error = "condition " + std::to_string(m) + ": non-finite sample " + std::to_string(s);
          return;
        }
        dist_sum += r.final_metrics.placement_error_m;
        batch.X.push_back(std::move(r.X));
        batch.U.push_back(std::move(r.U));
      }
      const Rollout eval = run_tvlg_episode(plant, view, start, static_cast<uint32_t>(m), false,
                                            episode_seed(config.seed, itr, m, 1 << 19));
      out.seconds_sampling = seconds_since(t0);
      out.stats.mean_final_distance_cm = 100.0 * dist_sum / N;
      out.stats.noiseless_final_distance_cm = 100.0 * eval.final_metrics.placement_error_m;
      out.stats.noiseless_constraint_ok = eval.final_metrics.constraint_ok;
      out.stats.noiseless_success = eval.final_metrics.success;

      // Dynamics (eq. 2).
      t0 = Clock::now();
      gps::LinearGaussianDynamics dyn;
      std::string failure = fit_condition_dynamics(
          config, batch, config.seed + 7919u * static_cast<uint64_t>(itr) + m, &L.prior, &dyn);
      if (!failure.empty()) {
        out.error = "condition " + std::to_string(m) + ": " + failure;
        return;
      }
      out.seconds_dynamics = seconds_since(t0);

      // Cost (eqs. 7–9) quadratised about the samples.
      t0 = Clock::now();
      gps::QuadraticCost cost;
      failure = quadratise_condition_cost(L.cost, batch, &cost, &out.stats.mean_cost);
      if (!failure.empty()) {
        out.error = "condition " + std::to_string(m) + ": " + failure;
        return;
      }

      // Step adjustment from the last step's predicted vs actual improvement.
      if (L.has_previous) {
        const double previous = expected_total_cost(L.previous_dynamics, L.previous_policy, L.previous_cost);
        const double predicted = expected_total_cost(L.previous_dynamics, L.policy, L.previous_cost);
        const double actual = expected_total_cost(dyn, L.policy, cost);
        if (std::isfinite(previous) && std::isfinite(predicted) && std::isfinite(actual)) {
          L.step_mult = gps::adjust_step_mult(L.step_mult, previous, predicted, actual, config.step)
                            .new_step_mult;
        }
      }

      gps::KlTrajOptResult opt;
      const gps::Status st = gps::optimize_trajectory_kl(dyn, cost, L.policy, L.step_mult, L.eta, config.traj_opt, &opt);
      if (st != gps::Status::kOk) {
        out.error = "condition " + std::to_string(m) + ": trajectory optimisation: " + gps::status_name(st);
        return;
      }
      out.seconds_traj_opt = seconds_since(t0);
      out.stats.kl = opt.kl;
      out.stats.kl_step = opt.kl_step;
      out.stats.eta = opt.eta;
      out.stats.step_mult = L.step_mult;
      out.stats.dual_outcome = gps::dual_outcome_name(opt.outcome);

      if (callbacks.on_dump) {
        ConditionIterationData data;
        data.samples = batch;
        data.dynamics = dyn;
        if (config.use_gmm_prior) {
          for (int t = 0; t + 1 < static_cast<int>(batch.X[0].rows()); ++t) {
            Eigen::MatrixXd tuples(N, 2 * dX + dU);
            for (int s = 0; s < N; ++s) {
              tuples.row(s) << batch.X[s].row(t), batch.U[s].row(t), batch.X[s].row(t + 1);
            }
            gps::NiwPrior p;
            if (gps::evaluate_dynamics_prior(L.prior, tuples, &p) == gps::Status::kOk) {
              data.prior_per_step.push_back(p);
            }
          }
        }
        data.cost = cost;
        data.previous = L.policy;
        data.next = opt.backward.policy;
        data.eta = opt.eta;
        data.kl_step = opt.kl_step;
        data.kl = opt.kl;
        callbacks.on_dump(itr, m, data);
      }

      L.previous_dynamics = std::move(dyn);
      L.previous_cost = std::move(cost);
      L.previous_policy = L.policy;
      L.has_previous = true;
      L.policy = opt.backward.policy;
      L.eta = opt.eta;
    };

    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) {
      pool.emplace_back([&, w] {
        for (int m = w; m < M; m += workers) {
          try {
            run_condition(m);
          } catch (const std::exception& e) {
            outcomes[m].error = "condition " + std::to_string(m) + ": " + e.what();
          }
        }
      });
    }
    for (auto& th : pool) th.join();

    IterationStats stats;
    stats.iteration = itr;
    stats.samples_so_far = N * (itr + 1);
    std::string error;
    for (int m = 0; m < M; ++m) {
      if (!outcomes[m].error.empty() && error.empty()) error = outcomes[m].error;
      stats.conditions.push_back(outcomes[m].stats);
      stats.mean_cost += outcomes[m].stats.mean_cost / M;
      stats.seconds_sampling += outcomes[m].seconds_sampling;
      stats.seconds_dynamics += outcomes[m].seconds_dynamics;
      stats.seconds_traj_opt += outcomes[m].seconds_traj_opt;
    }
    if (!error.empty()) {
      result.error = "iteration " + std::to_string(itr) + ": " + error +
                     "; kept the controllers of the last good iteration";
      break;
    }
    for (int m = 0; m < M; ++m) current[m] = learners[m].policy;
    result.policies = current;
    result.blob = export_controller_blob(current, T, info);
    result.history.push_back(stats);
    if (callbacks.on_iteration) callbacks.on_iteration(stats, result.blob);
  }

  BlobView final_view;
  if (blob_load(result.blob.data(), result.blob.size(), &final_view, nullptr) == Status::kOk) {
    for (int m = 0; m < M; ++m) {
      EpisodeStart start;
      start.condition = m;
      const Rollout r = run_tvlg_episode(*plants[m], final_view, start, static_cast<uint32_t>(m), false,
                                         episode_seed(config.seed, config.iterations, m, 1 << 19));
      result.final_distance_cm.push_back(100.0 * r.final_metrics.placement_error_m);
      result.final_success.push_back(r.final_metrics.success);
    }
  }
  return result;
}

}  // namespace gpsplace::host
