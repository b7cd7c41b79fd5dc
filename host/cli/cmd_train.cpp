// `gpsplace train --config FILE --out DIR [--seed S] [--iterations N] [--dump DIR2] [--keep-networks]`
// The config's `policy:` selects the trainer: lg (controller.blob) or cnn (policy.blob and
// policy_int8.blob).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "input_errors.hpp"
#include "config/yaml_section.hpp"
#include "sim/errors.hpp"
#include "train/badmm_trainer.hpp"
#include "train/cnn_run_directory.hpp"
#include "train/cnn_train_config.hpp"
#include "train/iteration_dump.hpp"
#include "train/policy_step_dump.hpp"
#include "train/lg_trainer.hpp"
#include "train/run_directory.hpp"
#include "train/train_config.hpp"

namespace gpsplace::cli {

namespace {

std::atomic<bool> g_interrupted{false};

void on_sigint(int) { g_interrupted.store(true); }

void print_progress(int done, int total, double last_distance_cm) {
  constexpr int kWidth = 30;
  const int filled = total > 0 ? done * kWidth / total : kWidth;
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d iterations, eval distance %.2f cm ", filled,
               "##############################", kWidth - filled, "", done, total, last_distance_cm);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

// `policy: cnn`: the CNN policy by BADMM (train/badmm_trainer.hpp) into policy.blob and
// policy_int8.blob.
int run_cnn_train(const std::string& config_path, const std::string& out_dir, const uint64_t* seed,
                  const int* iterations, const std::string& dump_dir, bool keep_networks) {
  host::CnnTrainConfig config;
  try {
    config = host::load_cnn_train_config(config_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace train: %s\n", e.what());
    return 2;
  }
  if (seed != nullptr) config.base.seed = *seed;
  if (iterations != nullptr) config.base.iterations = *iterations;
  const auto start = std::chrono::steady_clock::now();
  const host::DeploymentInfo info = host::deployment_info(config.base);
  host::CnnRunDirectory run(out_dir, static_cast<int>(info.condition_targets.size()));
  const bool tty = isatty(STDERR_FILENO) != 0;
  std::signal(SIGINT, on_sigint);
  host::CnnTrainCallbacks callbacks;
  callbacks.should_stop = [] { return g_interrupted.load(); };
  callbacks.on_iteration = [&](const host::CnnIterationStats& s, const std::vector<uint8_t>& blob) {
    run.record_iteration(s, blob);
    double mean_cnn = 0.0;
    for (const auto& c : s.conditions) mean_cnn += c.cnn_distance_cm / s.conditions.size();
    if (tty) print_progress(s.iteration + 1, config.base.iterations, mean_cnn);
  };
  if (keep_networks) {
    callbacks.on_network = [&](int itr, const std::vector<uint8_t>& float_blob, const std::vector<uint8_t>& int8_blob) {
      run.record_network(itr, float_blob, int8_blob);
    };
  }
  if (!dump_dir.empty()) {
    callbacks.on_policy_step = [&](const host::PolicyStepRecord& r) { host::write_policy_step_dump(dump_dir, r); };
  }
  const host::CnnTrainResult result = host::train_cnn_badmm(config, callbacks);
  std::signal(SIGINT, SIG_DFL);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (result.history.empty()) run.record_iteration({}, result.blob);  // the initial policy
  if (keep_networks) {
    for (const host::Int8TuningCandidate& c : result.int8_tuning_candidates) {
      run.record_int8_tuning_candidate(c.step, c.blob);
    }
  }
  run.finish(config, result, wall);
  for (const auto& s : result.history) {
    std::printf("iteration %2d  trajectories %4d (controller %d, cnn %d)  loss %9.4f  %6.1f s ", s.iteration,
                s.trajectories_after, s.counts.controller, s.counts.cnn, s.policy_loss_last, s.wall_seconds);
    for (const auto& c : s.conditions) std::printf(" %7.3f/%7.3f", c.controller_distance_cm, c.cnn_distance_cm);
    std::printf("  (controller/cnn cm per condition)");
    if (s.pose_pool_size > 0) std::printf("  pose %.2f / held out %.2f cm", s.pose_pool_cm, s.pose_holdout_cm);
    std::printf("\n");
  }
  std::printf("final CNN distance (cm):");
  for (double d : result.final_cnn_distance_cm) std::printf(" %.3f", d);
  std::printf("\n");
  if (config.cnn.network_selection != host::NetworkSelection::kLastIteration) {
    if (result.averaged_networks > 0) {
      std::printf("deployed network: the mean of the last %d policy steps' networks", result.averaged_networks);
    } else {
      std::printf("deployed network: iteration %d (%s)", result.selected_iteration,
                  host::network_selection_name(config.cnn.network_selection));
    }
    std::printf(", %d of %zu training conditions placed, distance (cm):", result.selected_cnn_successes,
                result.selected_cnn_distance_cm.size());
    for (double d : result.selected_cnn_distance_cm) std::printf(" %.3f", d);
    if (config.cnn.network_selection == host::NetworkSelection::kBestFloatAndInt8Runs) {
      std::printf("; in int8 %d of %zu placed, distance (cm):", result.selected_cnn_int8_successes,
                  result.selected_cnn_int8_distance_cm.size());
      for (double d : result.selected_cnn_int8_distance_cm) std::printf(" %.3f", d);
    }
    std::printf("\n");
  }
  std::printf("trajectories: controller %d, cnn %d", result.counts.controller, result.counts.cnn);
  if (result.label_only > 0) std::printf(", label-only cnn %d", result.label_only);
  std::printf("\n");
  std::printf("wrote %s (%.1f s)\n", run.blob_path().c_str(), wall);
  if (!result.blob_int8.empty()) {
    std::printf("wrote %s\n", run.int8_blob_path().c_str());
    const cnn::Int8ActionError& q = result.int8_action_error;
    if (q.samples > 0) {
      std::printf("int8 vs float action on %zu observations: RMS %.5f rad (float action RMS %.5f), max %.5f rad\n",
                  q.samples, q.rms_rad, q.float_rms_rad, q.max_abs_rad);
      std::printf("  error at FC2's input RMS %.5f, at FC2's output RMS %.5f (float FC2 output RMS %.5f)\n",
                  q.concat_rms, q.fc2_rms, q.fc2_float_rms);
    }
    const cnn::QuantisationAwareTuningReport& tuning = result.int8_tuning;
    if (tuning.steps > 0) {
      std::printf("  quantisation-aware tuning: %zu steps (%.1f s), rounded-network RMS gap %.5f -> %.5f rad (step %zu)\n",
                  tuning.steps, result.int8_tuning_seconds, std::sqrt(tuning.initial_mean_squared_gap),
                  std::sqrt(tuning.final_mean_squared_gap), tuning.best_step);
      for (const host::Int8TuningCandidate& c : result.int8_tuning_candidates) {
        std::printf("    step %4zu: gap %.5f rad, int8 noiseless runs placed %d/%d (mean %.2f cm)%s\n", c.step,
                    c.rms_gap_rad, c.placed, c.runs, c.mean_distance_cm, c.step == tuning.best_step ? "  <- exported" : "");
      }
    }
    const cnn::Int8ActionError& minmax = result.int8_action_error_minmax;
    if (minmax.samples > 0) {
      std::printf("  (the default quantisation instead — min/max, one FC2 scale, 8-bit head: RMS %.5f rad, max %.5f rad)\n",
                  minmax.rms_rad, minmax.max_abs_rad);
    }
  } else {
    std::fprintf(stderr, "gpsplace train: no int8 blob: %s\n", result.int8_error.c_str());
  }
  if (!result.error.empty()) {
    std::fprintf(stderr, "gpsplace train: %s\n", result.error.c_str());
    return 1;
  }
  if (result.stopped_early) {
    std::fprintf(stderr, "gpsplace train: interrupted after %zu iterations; the run directory holds the last "
                         "completed one\n", result.history.size());
    return 130;
  }
  return 0;
}

}  // namespace

int run_train(int argc, char** argv) {
  CLI::App app{"Train linear-Gaussian controllers by guided policy search"};
  std::string config_path, out_dir, dump_dir;
  bool keep_networks = false;
  uint64_t seed = 0;
  int iterations = 0;
  app.add_option("--config", config_path, "training config (YAML), e.g. host/configs/peg.yaml")->required();
  app.add_option("--out", out_dir, "output directory: controller.blob (policy: cnn: policy.blob, policy_int8.blob), log.csv, summary.json")->required();
  auto* seed_opt = app.add_option("--seed", seed, "override the config's seed");
  auto* itr_opt = app.add_option("--iterations", iterations, "override the number of iterations")
                      ->check(CLI::Range(1, 10000));
  app.add_option("--dump", dump_dir, "write per-iteration .npy dumps under this directory (lg: samples, dynamics, cost, controllers; cnn: the policy step's training set)");
  app.add_flag("--keep-networks", keep_networks,
               "policy: cnn: write every iteration's network to OUT/networks/ (iteration_<ii>.blob, iteration_<ii>_int8.blob; "
               "with cnn.int8_tuning.selection: training_runs also int8_tuning_step_<nnnn>.blob, every int8 blob it ran)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  host::TrainConfig config;
  try {
    config = host::load_train_config(config_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace train: %s\n", e.what());
    return 2;
  }
  if (*seed_opt) config.seed = seed;
  if (*itr_opt) config.iterations = iterations;

  return run_reporting_errors("train", 1, [&]() -> int {
    if (config.policy == "cnn") {
      return run_cnn_train(config_path, out_dir, *seed_opt ? &seed : nullptr, *itr_opt ? &iterations : nullptr,
                           dump_dir, keep_networks);
    }
    if (keep_networks) {
      std::fprintf(stderr, "gpsplace train: --keep-networks is for policy: cnn configs (%s has policy: %s)\n",
                   config_path.c_str(), config.policy.c_str());
      return 2;
    }
    const auto start = std::chrono::steady_clock::now();
    const host::DeploymentInfo info = host::deployment_info(config);
    host::RunDirectory run(out_dir, "controller.blob", static_cast<int>(info.condition_targets.size()));
    const bool tty = isatty(STDERR_FILENO) != 0;
    std::signal(SIGINT, on_sigint);

    host::TrainCallbacks callbacks;
    callbacks.should_stop = [] { return g_interrupted.load(); };
    callbacks.on_iteration = [&](const host::IterationStats& s, const std::vector<uint8_t>& blob) {
      run.record_iteration(s, blob);
      double mean_eval = 0.0;
      for (const auto& c : s.conditions) mean_eval += c.noiseless_final_distance_cm / s.conditions.size();
      if (tty) print_progress(s.iteration + 1, config.iterations, mean_eval);
    };
    if (!dump_dir.empty()) {
      callbacks.on_dump = [&](int itr, int m, const host::ConditionIterationData& d) {
        host::write_iteration_dump(dump_dir, itr, m, d);
      };
    }
    const host::TrainResult result = host::train_lg(config, callbacks);
    std::signal(SIGINT, SIG_DFL);
    if (result.history.empty()) run.record_iteration({}, result.blob);  // the initial controllers
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    run.write_summary(config, result, wall);

    for (const auto& s : result.history) {
      std::printf("iteration %2d  samples %3d  cost %10.4f ", s.iteration, s.samples_so_far, s.mean_cost);
      for (const auto& c : s.conditions) std::printf(" %7.3f", c.noiseless_final_distance_cm);
      std::printf("  (eval cm per condition)\n");
    }
    if (!result.final_distance_cm.empty()) {
      std::printf("final controllers, noise-free:");
      for (size_t m = 0; m < result.final_distance_cm.size(); ++m) {
        std::printf("  [%zu] %.3f cm%s", m, result.final_distance_cm[m], result.final_success[m] ? "" : " (fail)");
      }
      std::printf("\n");
    }
    std::printf("wrote %s (%.1f s)\n", run.blob_path().c_str(), wall);
    if (!result.error.empty()) {
      std::fprintf(stderr, "gpsplace train: %s\n", result.error.c_str());
      return 1;
    }
    if (result.stopped_early) {
      std::fprintf(stderr, "gpsplace train: interrupted after %zu iterations; the run directory holds "
                           "the last completed one\n", result.history.size());
      return 130;
    }
    return 0;
  });
}

}  // namespace gpsplace::cli
