#include "train/cnn_run_directory.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "blob/blob_writer.hpp"
#include "train/run_directory.hpp"

namespace gpsplace::host {

CnnRunDirectory::CnnRunDirectory(std::string dir, int conditions) : dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error(dir_ + ": cannot create the output directory: " + ec.message());
  blob_path_ = dir_ + "/policy.blob";
  log_.open(dir_ + "/log.csv", std::ios::trunc);
  if (!log_) throw std::runtime_error(dir_ + "/log.csv: cannot write");
  log_ << "iteration,trajectories_before,trajectories_after,controller_trajectories,cnn_trajectories,"
          "label_only_trajectories,policy_loss_first,policy_loss_last,policy_action_rms,policy_target_rms,policy_set_size,"
          "policy_fresh_rms,pose_pool_size,pose_pool_cm,pose_holdout_cm,selection_targets_placed,selection_targets_cm,"
          "selection_targets_int8_placed,selection_targets_int8_cm";
  for (int m = 0; m < conditions; ++m) {
    log_ << ",main_" << m << ",controller_dist_cm_" << m << ",cnn_dist_cm_" << m << ",kl_" << m << ",eta_" << m
         << ",step_mult_" << m << ",policy_weight_" << m << ",policy_kl_" << m << ",centre_" << m
         << ",estimate_cm_controller_last_" << m << ",estimate_cm_cnn_last_" << m << ",cnn_int8_dist_cm_" << m;
  }
  log_ << ",seconds_sampling,seconds_dynamics,seconds_traj_opt,seconds_policy,wall_seconds\n";
  log_.flush();
}

void CnnRunDirectory::record_iteration(const CnnIterationStats& s, const std::vector<uint8_t>& blob) {
  write_blob_file_atomic(blob_path_, blob);
  char buf[320];
  std::snprintf(buf, sizeof buf, "%d,%d,%d,%d,%d,%d,%.9g,%.9g,%.6g,%.6g,%d,%.6g,%d,%.4f,%.4f,%d,%.4f,%d,%.4f", s.iteration,
                s.trajectories_before, s.trajectories_after, s.counts.controller, s.counts.cnn, s.label_only,
                s.policy_loss_first, s.policy_loss_last, s.policy_action_rms, s.policy_target_rms, s.policy_set_size,
                s.policy_fresh_rms, s.pose_pool_size, s.pose_pool_cm, s.pose_holdout_cm, s.selection_targets_placed,
                s.selection_targets_cm, s.selection_targets_int8_placed, s.selection_targets_int8_cm);
  log_ << buf;
  for (const auto& c : s.conditions) {
    std::snprintf(buf, sizeof buf, ",%s,%.6f,%.6f,%.6g,%.6g,%.6g,%.6g,%.6g,%s,%.4f,%.4f,%.6f", sample_method_name(c.main),
                  c.controller_distance_cm, c.cnn_distance_cm, c.kl, c.eta, c.step_mult, c.mean_policy_weight,
                  c.policy_kl, c.step_held ? "held" : (c.centred_on_policy ? "policy" : "controller"),
                  c.controller_last_estimate_cm, c.cnn_last_estimate_cm, c.cnn_int8_distance_cm);
    log_ << buf;
  }
  std::snprintf(buf, sizeof buf, ",%.4f,%.4f,%.4f,%.4f,%.4f\n", s.seconds_sampling, s.seconds_dynamics,
                s.seconds_traj_opt, s.seconds_policy, s.wall_seconds);
  log_ << buf;
  log_.flush();
  record_estimates(s);
}

std::string CnnRunDirectory::networks_dir() const {
  const std::string networks = dir_ + "/networks";
  std::error_code ec;
  std::filesystem::create_directories(networks, ec);
  if (ec) throw std::runtime_error(networks + ": cannot create: " + ec.message());
  return networks;
}

void CnnRunDirectory::record_network(int iteration, const std::vector<uint8_t>& float_blob,
                                     const std::vector<uint8_t>& int8_blob) {
  const std::string networks = networks_dir();
  char name[64];
  std::snprintf(name, sizeof name, "/iteration_%02d", iteration);
  write_blob_file_atomic(networks + name + ".blob", float_blob);
  if (!int8_blob.empty()) write_blob_file_atomic(networks + name + "_int8.blob", int8_blob);
}

void CnnRunDirectory::record_int8_tuning_candidate(size_t step, const std::vector<uint8_t>& int8_blob) {
  const std::string networks = networks_dir();
  char name[64];
  std::snprintf(name, sizeof name, "/int8_tuning_step_%04zu.blob", step);
  write_blob_file_atomic(networks + name, int8_blob);
}

void CnnRunDirectory::record_estimates(const CnnIterationStats& s) {
  bool any = false;
  for (const auto& c : s.conditions) any = any || !c.controller_estimate_cm.empty() || !c.cnn_estimate_cm.empty();
  if (!any) return;
  if (!estimates_.is_open()) {
    estimates_.open(dir_ + "/estimates.csv", std::ios::trunc);
    if (!estimates_) throw std::runtime_error(dir_ + "/estimates.csv: cannot write");
    estimates_ << "iteration,condition,method,t,estimate_cm,dx_cm,dy_cm,dz_cm\n";
  }
  char buf[200];
  auto rows = [&](int condition, const char* method, const std::vector<double>& estimate_cm,
                  const std::vector<std::array<double, 3>>& offset_cm) {
    for (size_t t = 0; t < estimate_cm.size(); ++t) {
      const std::array<double, 3> d = t < offset_cm.size() ? offset_cm[t] : std::array<double, 3>{NAN, NAN, NAN};
      std::snprintf(buf, sizeof buf, "%d,%d,%s,%zu,%.4f,%.4f,%.4f,%.4f\n", s.iteration, condition, method, t,
                    estimate_cm[t], d[0], d[1], d[2]);
      estimates_ << buf;
    }
  };
  for (size_t m = 0; m < s.conditions.size(); ++m) {
    const CnnConditionIterationStats& c = s.conditions[m];
    rows(static_cast<int>(m), "controller", c.controller_estimate_cm, c.controller_offset_cm);
    rows(static_cast<int>(m), "cnn", c.cnn_estimate_cm, c.cnn_offset_cm);
  }
  estimates_.flush();
}

void CnnRunDirectory::finish(const CnnTrainConfig& config, const CnnTrainResult& result, double wall_seconds) {
  // The deployed network's blob (cnn.network_selection) replaces the last iteration's.
  if (!result.blob.empty()) write_blob_file_atomic(blob_path_, result.blob);
  if (!result.blob_int8.empty()) write_blob_file_atomic(int8_blob_path(), result.blob_int8);
  nlohmann::json j;
  j["task"] = sim::task_name(config.base.task.kind);
  j["policy"] = "cnn";
  j["config"] = config.base.source_file;
  j["seed"] = config.base.seed;
  j["sampling"] = sampling_scheme_name(config.sampling.scheme);
  j["epsilon"] = config.sampling.epsilon;
  j["label_runs"] = config.sampling.label_runs;
  j["cross_condition_states"] = config.cnn.cross_condition_states;
  j["shifted_states"] = {{"per_episode", config.cnn.shifted_states.per_episode},
                         {"margin_m", config.cnn.shifted_states.margin}};
  j["late_step_weight"] = config.cnn.late_step_weight;
  const PoseRegressionSettings& pose = config.cnn.pose_regression;
  j["pose_regression"] = pose.images_per_iteration > 0
                             ? nlohmann::json{{"images_per_iteration", pose.images_per_iteration},
                                              {"weight", pose.weight}, {"margin", pose.margin}, {"pool", pose.pool},
                                              {"holdout", pose.holdout}, {"object_offset", pose.object_offset},
                                              {"arm_follows_target", pose.arm_follows_target}}
                             : nlohmann::json(nullptr);
  j["iterations_completed"] = result.history.size();
  j["stopped_early"] = result.stopped_early;
  j["error"] = result.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(result.error);
  j["blob"] = blob_path_;
  j["blob_int8"] = result.blob_int8.empty() ? nlohmann::json(nullptr) : nlohmann::json(int8_blob_path());
  j["int8_head_bits"] = config.cnn.int8_head_bits;
  j["int8_error"] = result.int8_error.empty() ? nlohmann::json(nullptr) : nlohmann::json(result.int8_error);
  const auto action_error_json = [](const cnn::Int8ActionError& q) {
    return q.samples > 0 ? nlohmann::json{{"samples", q.samples},
                                          {"rms_rad", q.rms_rad},
                                          {"max_abs_rad", q.max_abs_rad},
                                          {"float_rms_rad", q.float_rms_rad},
                                          {"feature_point_rms", q.feature_point_rms},
                                          {"concat_rms", q.concat_rms},
                                          {"fc2_rms", q.fc2_rms},
                                          {"fc2_float_rms", q.fc2_float_rms}}
                         : nlohmann::json(nullptr);
  };
  j["int8_action_error"] = action_error_json(result.int8_action_error);
  j["int8_action_error_minmax"] = action_error_json(result.int8_action_error_minmax);
  const cnn::QuantisationAwareTuningReport& tuning = result.int8_tuning;
  j["int8_tuning"] = config.cnn.int8_tuning_steps > 0
                         ? nlohmann::json{{"steps", config.cnn.int8_tuning_steps},
                                          {"learning_rate", config.cnn.int8_tuning_learning_rate},
                                          {"batch_size", config.cnn.int8_tuning_batch_size},
                                          {"check_every", config.cnn.int8_tuning_check_every},
                                          {"steps_taken", tuning.steps},
                                          {"best_step", tuning.best_step},
                                          {"initial_rms_gap_rad", std::sqrt(tuning.initial_mean_squared_gap)},
                                          {"final_rms_gap_rad", std::sqrt(tuning.final_mean_squared_gap)},
                                          {"seconds", result.int8_tuning_seconds}}
                         : nlohmann::json(nullptr);
  if (config.cnn.int8_tuning_steps > 0) {
    j["int8_tuning"]["selection"] = config.cnn.int8_tuning_by_training_runs ? "training_runs" : "smallest_gap";
    nlohmann::json candidates = nlohmann::json::array();
    for (const Int8TuningCandidate& c : result.int8_tuning_candidates) {
      candidates.push_back({{"step", c.step},
                            {"rms_gap_rad", c.rms_gap_rad},
                            {"placed", c.placed},
                            {"placed_at_conditions", c.placed_at_conditions},
                            {"runs", c.runs},
                            {"mean_distance_cm", c.mean_distance_cm}});
    }
    j["int8_tuning"]["candidates"] = candidates;
  }
  const int total = result.counts.total();
  j["trajectories"] = {{"controller", result.counts.controller},
                       {"cnn", result.counts.cnn},
                       {"total", total},
                       {"cnn_ratio", total > 0 ? static_cast<double>(result.counts.cnn) / total : 0.0},
                       {"label_only", result.label_only}};
  j["final_cnn_distance_cm"] = result.final_cnn_distance_cm;
  j["final_cnn_successes"] = result.final_cnn_successes;
  j["network_selection"] = network_selection_name(config.cnn.network_selection);
  j["selected_iteration"] = result.selected_iteration;
  j["selected_cnn_distance_cm"] = result.selected_cnn_distance_cm;
  j["selected_cnn_successes"] = result.selected_cnn_successes;
  if (config.cnn.selection_targets > 0) {
    j["selection_targets"] = result.selection_targets;
    j["selection_rank"] = config.cnn.selection_vertices_first ? "vertices_first" : "pooled";
    j["selected_target_distance_cm"] = result.selected_target_distance_cm;
    j["selected_target_successes"] = result.selected_target_successes;
    if (config.cnn.network_selection == NetworkSelection::kBestFloatAndInt8Runs) {
      j["selected_target_int8_distance_cm"] = result.selected_target_int8_distance_cm;
      j["selected_target_int8_successes"] = result.selected_target_int8_successes;
    }
  }
  if (config.cnn.network_selection == NetworkSelection::kBestFloatAndInt8Runs) {
    j["final_cnn_int8_distance_cm"] = result.final_cnn_int8_distance_cm;
    j["final_cnn_int8_successes"] = result.final_cnn_int8_successes;
    j["selected_cnn_int8_distance_cm"] = result.selected_cnn_int8_distance_cm;
    j["selected_cnn_int8_successes"] = result.selected_cnn_int8_successes;
  }
  j["averaged_networks"] = result.averaged_networks;
  const auto& a = config.cnn.architecture;
  j["architecture"] = {{"image", {a.image_height, a.image_width, a.image_channels}},
                       {"conv1", a.conv1_channels}, {"conv2", a.conv2_channels},
                       {"pool_after_conv2", a.pool_after_conv2}, {"fc1", a.fc1_outputs}, {"fc2", a.fc2_outputs},
                       {"image_features", a.soft_argmax ? "soft_argmax" : "flatten"},
                       {"linear_skip", a.linear_skip},
                       {"robot_input", robot_input_name(config.cnn.robot_input)},
                       {"unread_robot_inputs", unread_robot_inputs_name(config.cnn.unread_robot_inputs)},
                       {"phase_input", config.cnn.phase_input},
                       {"image_to_fc2", a.image_to_fc2}};
  double sampling = 0, dynamics = 0, traj = 0, policy = 0, iter_wall = 0;
  for (const auto& it : result.history) {
    sampling += it.seconds_sampling;
    dynamics += it.seconds_dynamics;
    traj += it.seconds_traj_opt;
    policy += it.seconds_policy;
    iter_wall += it.wall_seconds;
  }
  j["cpu_seconds"] = {{"sampling", sampling}, {"dynamics", dynamics}, {"traj_opt", traj}, {"policy", policy}};
  j["wall_seconds"] = wall_seconds;
  j["wall_seconds_per_iteration"] = result.history.empty() ? 0.0 : iter_wall / result.history.size();
  write_text_file_atomic(dir_ + "/summary.json", j.dump(2) + "\n");
}

}  // namespace gpsplace::host
