// A short CNN training run (16x16 camera, 2 iterations) through `gpsplace train`: the run
// directory holds a float and an int8 policy blob that load with their CNN sections and evaluate
// with `gpsplace eval --policy cnn`; Table IV counts add up; a non-finite CNN loss stops
// training with a message and keeps the last good blob; a CNN whose input size differs from the
// camera is refused with a message naming both sizes.
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "blob/blob_writer.hpp"
#include "config/yaml_section.hpp"
#include "train/badmm_trainer.hpp"
#include "train/cnn_evaluate.hpp"
#include "train/cnn_run_directory.hpp"
#include "train/cnn_train_config.hpp"
#include "train/policy_step_dump.hpp"
#include "train/training_runs_record.hpp"
#include "sim/plant.hpp"

namespace gpsplace::host {
namespace {

// ctest runs the tests of one binary as parallel processes: every path carries the process id.
std::string unique_temp(const std::string& name) {
  return ::testing::TempDir() + "gpsplace_" + std::to_string(::getpid()) + "_" + name;
}

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

CommandResult run(const std::string& command) {
  CommandResult r;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen((command + " 2>&1").c_str(), "r"), pclose);
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe.get())) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe.release());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// peg_cnn_fast.yaml with a 16x16 camera, 2 iterations, N = 3 and short policy steps.
std::string tiny_config(const std::string& dir, int width) {
  std::string text = read_text(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast.yaml");
  auto replace_line = [&](const std::string& key_prefix, const std::string& line) {
    const size_t at = text.find(key_prefix);
    EXPECT_NE(at, std::string::npos) << key_prefix;
    text.replace(at, text.find('\n', at) - at, line);
  };
  const double f = 260.0 * width / 200.0, c = width / 2.0;
  replace_line("  camera:", "  camera: {width: " + std::to_string(width) + ", height: 16, fx: " + std::to_string(f) +
                                ", fy: " + std::to_string(f) + ", cx: " + std::to_string(c) + ", cy: 8.0}");
  replace_line("  iterations:", "  iterations: 2");
  replace_line("  samples_per_condition:", "  samples_per_condition: 3");
  replace_line("  train_steps:", "  train_steps: 20");
  replace_line("  calibration_samples:", "  calibration_samples: 40");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/tiny_w" + std::to_string(width) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

// The tiny config at `dir` with `line` added to its cnn section (before calibration_samples),
// written to dir/name.
std::string tiny_config_with_cnn_key(const std::string& dir, const std::string& name, const std::string& line) {
  std::string t = read_text(tiny_config(dir, 16));
  t.insert(t.find("  calibration_samples:"), line + "\n");
  const std::string path = dir + "/" + name;
  std::ofstream(path) << t;
  return path;
}

class CnnTrainingRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = unique_temp("gpsplace_cnn_run");
    std::filesystem::remove_all(dir_);
    config_ = tiny_config(dir_, 16);
    train_ = run(std::string(GPSPLACE_CLI) + " train --config " + config_ + " --out " + dir_ + "/run --dump " + dir_ +
                 "/dump --keep-networks");
  }
  static std::string dir_, config_;
  static CommandResult train_;
};
std::string CnnTrainingRun::dir_, CnnTrainingRun::config_;
CommandResult CnnTrainingRun::train_;

TEST_F(CnnTrainingRun, WritesFloatAndInt8BlobsWithTheCnnSections) {
  ASSERT_EQ(train_.exit_code, 0) << train_.out;
  for (const char* name : {"policy.blob", "policy_int8.blob"}) {
    ValidatedBlob blob;
    std::string message;
    ASSERT_TRUE(read_blob_file(dir_ + "/run/" + name, &blob, &message)) << message;
    ASSERT_EQ(blob.status, Status::kOk) << describe_blob_error(blob.error);
    ASSERT_TRUE(blob.view.has_cnn);
    EXPECT_EQ(blob.view.cnn.dims.image_width, 16u);
    EXPECT_EQ(blob.view.cnn.dims.fc1_outputs, 26u);
    EXPECT_EQ(blob.view.tvlg.conditions, 4u);  // the TVLG controllers are in the blob too
    EXPECT_STREQ(cnn_format_name(blob.view), std::string(name) == "policy.blob" ? "float" : "int8");
  }
}

// --keep-networks: every iteration's network as a float and an int8 blob. The last pair is the
// deployed one byte for byte (network_selection: last_iteration; the export quantises as the
// callback does), the first is another network. An LG config refuses the flag.
TEST_F(CnnTrainingRun, KeepNetworksWritesEveryIterationsFloatAndInt8Blob) {
  ASSERT_EQ(train_.exit_code, 0) << train_.out;
  const std::string networks = dir_ + "/run/networks/";
  for (const char* name : {"iteration_00.blob", "iteration_00_int8.blob", "iteration_01.blob", "iteration_01_int8.blob"}) {
    ValidatedBlob blob;
    std::string message;
    ASSERT_TRUE(read_blob_file(networks + name, &blob, &message)) << message;
    ASSERT_EQ(blob.status, Status::kOk) << name << ": " << describe_blob_error(blob.error);
    EXPECT_STREQ(cnn_format_name(blob.view), std::string(name).find("int8") != std::string::npos ? "int8" : "float");
  }
  EXPECT_FALSE(std::filesystem::exists(networks + "iteration_02.blob"));
  EXPECT_EQ(read_text(networks + "iteration_01.blob"), read_text(dir_ + "/run/policy.blob"));
  EXPECT_EQ(read_text(networks + "iteration_01_int8.blob"), read_text(dir_ + "/run/policy_int8.blob"));
  EXPECT_NE(read_text(networks + "iteration_00.blob"), read_text(dir_ + "/run/policy.blob"));
  EXPECT_NE(read_text(networks + "iteration_00_int8.blob"), read_text(dir_ + "/run/policy_int8.blob"));

  const CommandResult lg = run(std::string(GPSPLACE_CLI) + " train --config " GPSPLACE_SOURCE_DIR
                               "/host/configs/peg.yaml --out " + dir_ + "/lg --keep-networks");
  EXPECT_EQ(lg.exit_code, 2) << lg.out;
  EXPECT_NE(lg.out.find("--keep-networks is for policy: cnn"), std::string::npos) << lg.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/lg/controller.blob"));
}

TEST_F(CnnTrainingRun, SummaryCountsTrajectoriesByMethod) {
  ASSERT_EQ(train_.exit_code, 0) << train_.out;
  const nlohmann::json s = nlohmann::json::parse(read_text(dir_ + "/run/summary.json"));
  EXPECT_EQ(s["policy"], "cnn");
  EXPECT_EQ(s["iterations_completed"], 2);
  // ε-greedy with N = 3: N − 1 = 2 kept per condition per iteration, 4 conditions, 2 iterations.
  EXPECT_EQ(s["trajectories"]["total"], 16);
  EXPECT_EQ(s["trajectories"]["controller"].get<int>() + s["trajectories"]["cnn"].get<int>(), 16);
  EXPECT_EQ(s["trajectories"]["label_only"], 0);  // sampling.label_runs is off in the shipped configs
  EXPECT_EQ(s["final_cnn_distance_cm"].size(), 4u);
  // network_selection is last_iteration in the shipped configs: the last network is deployed.
  EXPECT_EQ(s["network_selection"], "last_iteration");
  EXPECT_EQ(s["selected_iteration"], 1);
  EXPECT_EQ(s["selected_cnn_distance_cm"], s["final_cnn_distance_cm"]);
  EXPECT_EQ(s["selected_cnn_successes"], s["final_cnn_successes"]);
  for (const auto& d : s["final_cnn_distance_cm"]) EXPECT_TRUE(std::isfinite(d.get<double>()));
  // The int8 network against the float one on the last policy step's observations (N - 1 = 2
  // kept a condition, 20 steps, 4 conditions; no perturbed states in peg_cnn_fast.yaml).
  const nlohmann::json& q = s["int8_action_error"];
  ASSERT_TRUE(q.is_object()) << q.dump();
  EXPECT_EQ(q["samples"], 160);
  EXPECT_GT(q["float_rms_rad"].get<double>(), 0.0);
  EXPECT_GT(q["rms_rad"].get<double>(), 0.0);
  EXPECT_LT(q["rms_rad"].get<double>(), 0.2 * q["float_rms_rad"].get<double>());
  EXPECT_GE(q["max_abs_rad"].get<double>(), q["rms_rad"].get<double>());
  EXPECT_GT(q["concat_rms"].get<double>(), 0.0);
  EXPECT_GT(q["fc2_float_rms"].get<double>(), q["fc2_rms"].get<double>());
  EXPECT_TRUE(s["int8_action_error_minmax"].is_null());  // calibration_joint_coverage is 1: no comparison
  const std::string log = read_text(dir_ + "/run/log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 3);  // header + 2 iterations
  // Without cnn.pose_regression there is no target estimate to record.
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/run/estimates.csv"));
}

// estimates.csv: one row per iteration, condition, noiseless run and control step, in that order.
TEST(CnnRunDirectory, EstimatesPerStepBesideTheObjectsOffset) {
  const std::string dir = unique_temp("gpsplace_cnn_estimates");
  std::filesystem::remove_all(dir);
  CnnRunDirectory run(dir, 2);
  CnnIterationStats s;
  s.iteration = 3;
  s.conditions.resize(2);
  s.conditions[0].controller_estimate_cm = {0.25, 0.5};
  s.conditions[0].controller_offset_cm = {std::array<double, 3>{1.0, -2.0, 7.5}, std::array<double, 3>{0.5, 0.0, 5.0}};
  s.conditions[0].cnn_estimate_cm = {0.25, 1.5};
  s.conditions[0].cnn_offset_cm = {std::array<double, 3>{1.0, -2.0, 7.5}, std::array<double, 3>{2.0, 0.25, 4.75}};
  s.conditions[1].cnn_estimate_cm = {3.0};
  s.conditions[1].cnn_offset_cm = {std::array<double, 3>{0.0, 0.0, 0.0}};
  run.record_iteration(s, std::vector<uint8_t>{});
  s.iteration = 4;
  s.conditions.assign(2, CnnConditionIterationStats{});  // an iteration without estimates adds no row
  run.record_iteration(s, std::vector<uint8_t>{});
  EXPECT_EQ(read_text(dir + "/estimates.csv"),
            "iteration,condition,method,t,estimate_cm,dx_cm,dy_cm,dz_cm\n"
            "3,0,controller,0,0.2500,1.0000,-2.0000,7.5000\n"
            "3,0,controller,1,0.5000,0.5000,0.0000,5.0000\n"
            "3,0,cnn,0,0.2500,1.0000,-2.0000,7.5000\n"
            "3,0,cnn,1,1.5000,2.0000,0.2500,4.7500\n"
            "3,1,cnn,0,3.0000,0.0000,0.0000,0.0000\n");
  std::filesystem::remove_all(dir);
}

TEST_F(CnnTrainingRun, EvalPolicyCnnReportsJson) {
  ASSERT_EQ(train_.exit_code, 0) << train_.out;
  const std::string cli = std::string(GPSPLACE_CLI) + " eval --config " + config_ + " --policy cnn --json";
  const CommandResult at_conditions = run(cli + " --blob " + dir_ + "/run/policy.blob --quant float");
  ASSERT_EQ(at_conditions.exit_code, 0) << at_conditions.out;
  const nlohmann::json j = nlohmann::json::parse(at_conditions.out);
  EXPECT_EQ(j["policy"], "cnn");
  EXPECT_EQ(j["task"], "peg");
  ASSERT_EQ(j["runs"].size(), 4u);
  for (const auto& r : j["runs"]) EXPECT_TRUE(std::isfinite(r["placement_error_cm"].get<double>()));

  const CommandResult at_target =
      run(cli + " --blob " + dir_ + "/run/policy_int8.blob --quant int8 --target -0.72,-0.15,0.17 --runs 2");
  ASSERT_EQ(at_target.exit_code, 0) << at_target.out;
  const nlohmann::json t = nlohmann::json::parse(at_target.out);
  ASSERT_EQ(t["runs"].size(), 2u);
  EXPECT_EQ(t["runs"][0]["condition"], -1);
  EXPECT_NEAR(t["runs"][0]["target"][0].get<double>(), -0.72, 1e-12);
  // Noise-free and deterministic: both runs give the same error.
  EXPECT_EQ(t["runs"][0]["placement_error_cm"], t["runs"][1]["placement_error_cm"]);

  const CommandResult wrong_quant = run(cli + " --blob " + dir_ + "/run/policy.blob --quant int8");
  EXPECT_EQ(wrong_quant.exit_code, 2);
  EXPECT_NE(wrong_quant.out.find("the blob's CNN is float"), std::string::npos) << wrong_quant.out;
  const CommandResult bad_target = run(cli + " --blob " + dir_ + "/run/policy.blob --target 1,2");
  EXPECT_EQ(bad_target.exit_code, 2);
  EXPECT_NE(bad_target.out.find("--target '1,2'"), std::string::npos) << bad_target.out;
}

// --dump writes every policy step's training set; it reads back whole, and the offline
// held-out study runs on it.
TEST_F(CnnTrainingRun, DumpsThePolicyStepAndTheHeldOutStudyReadsIt) {
  ASSERT_EQ(train_.exit_code, 0) << train_.out;
  for (int itr = 0; itr < 2; ++itr) {
    PolicyStepDump dump;
    std::string error;
    const std::string step = dir_ + "/dump/itr_00" + std::to_string(itr) + "/policy_step";
    ASSERT_TRUE(read_policy_step_dump(step, &dump, &error)) << error;
    // 4 conditions × (N − 1 = 2) kept samples × T = 20.
    ASSERT_EQ(dump.set.count, 160u);
    EXPECT_EQ(dump.image_height, 16);
    EXPECT_EQ(dump.image_width, 16);
    EXPECT_EQ(dump.image_channels, 3);
    EXPECT_EQ(dump.set.images.size(), 160u * 16 * 16 * 3);
    EXPECT_EQ(dump.set.joint_info.size(), 160u * 12);
    EXPECT_EQ(dump.set.precision.size(), 160u * 36);
    for (size_t i = 0; i < dump.set.count; ++i) {
      EXPECT_EQ(dump.time_step[i], static_cast<int>(i % 20));
      EXPECT_EQ(dump.condition[i], static_cast<int>(i / 40));
      EXPECT_EQ(dump.sample[i], static_cast<int>(i / 20 % 2));
      EXPECT_EQ(dump.round[i], 0);
    }
    for (float a : dump.set.target_action) EXPECT_LE(std::abs(a), 0.1f + 1e-6f);
  }
  const CommandResult study = run(std::string(GPSPLACE_POLICY_HOLDOUT) + " --dump " + dir_ +
                                  "/dump/itr_001/policy_step --config " + config_ +
                                  " --holdout-sample 1 --weight-decay 0.005,0.5 --steps 5 --rounds 2");
  ASSERT_EQ(study.exit_code, 0) << study.out;
  std::istringstream lines(study.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "weight_decay,adam_steps,train_rms,heldout_rms,heldout_target_rms,open_loop_rms,train_samples,heldout_samples");
  int rows = 0;
  while (std::getline(lines, line)) {
    double wd, steps, train_rms, held, target, open_loop, n_train, n_held;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &wd, &steps, &train_rms, &held, &target,
                          &open_loop, &n_train, &n_held), 8) << line;
    EXPECT_EQ(n_train, 80);  // sample 0 of every condition
    EXPECT_EQ(n_held, 80);
    EXPECT_GT(held, 0.0);
    EXPECT_GT(target, 0.0);
    EXPECT_GE(open_loop, 0.0);
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  // One condition, joints only: 1 training and 1 held-out sample of T = 20 steps.
  const CommandResult one = run(std::string(GPSPLACE_POLICY_HOLDOUT) + " --dump " + dir_ +
                                "/dump/itr_001/policy_step --config " + config_ +
                                " --holdout-sample 1 --steps 5 --rounds 1 --condition 2 --blank-images");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  EXPECT_NE(one.out.find(",20,20\n"), std::string::npos) << one.out;
  // Per time step: one row for each t < T, 6 values (one state × dU) each, errors finite.
  const std::string per_step = dir_ + "/per_step.csv";
  const CommandResult steps = run(std::string(GPSPLACE_POLICY_HOLDOUT) + " --dump " + dir_ +
                                  "/dump/itr_001/policy_step --config " + config_ +
                                  " --holdout-sample 1 --steps 5 --rounds 1 --condition 2 --per-step " + per_step);
  ASSERT_EQ(steps.exit_code, 0) << steps.out;
  std::istringstream step_lines(read_text(per_step));
  std::getline(step_lines, line);
  EXPECT_EQ(line, "time_step,heldout_rms,heldout_target_rms,open_loop_rms,heldout_quu_rms,heldout_target_quu_rms,values");
  int t_expected = 0;
  while (std::getline(step_lines, line)) {
    int t = -1, values = 0;
    double held, target, open_loop, held_quu, target_quu;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%lf,%lf,%d", &t, &held, &target, &open_loop, &held_quu,
                          &target_quu, &values), 7) << line;
    EXPECT_EQ(t, t_expected++);
    EXPECT_EQ(values, 6);
    for (double v : {held, target, open_loop, held_quu, target_quu}) EXPECT_TRUE(std::isfinite(v) && v >= 0.0) << line;
  }
  EXPECT_EQ(t_expected, 20);
  const CommandResult missing = run(std::string(GPSPLACE_POLICY_HOLDOUT) + " --dump " + dir_ + "/dump/itr_009/policy_step --config " + config_);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.out.find("itr_009/policy_step/images.npy"), std::string::npos) << missing.out;
}

TEST_F(CnnTrainingRun, CameraThatDisagreesWithTheNetworkIsAClearError) {
  ASSERT_EQ(train_.exit_code, 0) << train_.out;
  const std::string wide = tiny_config(dir_, 20);  // camera 20x16, network 16x16
  const CommandResult r = run(std::string(GPSPLACE_CLI) + " eval --config " + wide + " --policy cnn --blob " + dir_ +
                              "/run/policy.blob");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("expects 16x16x3 images but the camera renders 20x16x3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("plant.camera"), std::string::npos) << r.out;
}

TEST(CnnTraining, NonFiniteLossStopsWithAMessageAndKeepsTheLastGoodBlob) {
  const std::string dir = unique_temp("gpsplace_cnn_nan");
  CnnTrainConfig config = load_cnn_train_config(tiny_config(dir, 16));
  config.base.iterations = 2;
  config.cnn.learning_rate = 1e30;  // the first Adam step makes the weights ~1e30, the next loss Inf
  std::vector<std::vector<uint8_t>> good;
  CnnTrainCallbacks callbacks;
  callbacks.on_iteration = [&](const CnnIterationStats&, const std::vector<uint8_t>& blob) { good.push_back(blob); };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  EXPECT_NE(result.error.find("kNonFiniteLoss"), std::string::npos) << result.error;
  EXPECT_NE(result.error.find("kept the blob of the last good iteration"), std::string::npos) << result.error;
  EXPECT_TRUE(result.history.empty());
  EXPECT_TRUE(result.blob_int8.empty());
  // The kept blob is the initial one (no iteration completed) and loads with its CNN.
  ValidatedBlob blob;
  load_blob_bytes(result.blob, &blob);
  ASSERT_EQ(blob.status, Status::kOk) << describe_blob_error(blob.error);
  EXPECT_TRUE(blob.view.has_cnn);
  EXPECT_TRUE(good.empty());
}

// replay_iterations: 2 — the policy step trains on this round's and the previous round's kept
// samples: 4 conditions × (N − 1 = 2) × T = 20 steps = 160 time steps a round.
// The tiny config with short policy steps over this round and the previous one.
// The config file at `path` must be refused with a ConfigError whose message names `key`.
void expect_config_error_naming(const std::string& path, const std::string& key) {
  try {
    load_cnn_train_config(path);
    ADD_FAILURE() << "accepted " << path << " (expected an error naming " << key << ")";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

CnnTrainConfig two_round_replay_config(const std::string& name, int iterations) {
  CnnTrainConfig config = load_cnn_train_config(tiny_config(unique_temp(name), 16));
  config.base.iterations = iterations;
  config.cnn.train_steps = 5;
  config.cnn.replay_iterations = 2;
  return config;
}

// cnn.network_selection: best_training_runs — the blobs hold the network whose noiseless runs
// at the training conditions placed the most objects, then ended nearest on average: the runs
// of the next sampling round for an earlier network, the final runs for the last one (a tie
// goes to the earlier, and against the last to the last). The float blob is that iteration's
// bit for bit and the int8 blob carries the same controllers.
TEST(CnnTraining, BestTrainingRunsDeploysTheNetworkWhoseNoiselessRunsDidBest) {
  const std::string dir = unique_temp("gpsplace_cnn_select");
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "bad.yaml", "  network_selection: best"),
                             "cnn.network_selection");
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).cnn.network_selection, NetworkSelection::kLastIteration);
  CnnTrainConfig config =
      load_cnn_train_config(tiny_config_with_cnn_key(dir, "best.yaml", "  network_selection: best_training_runs"));
  ASSERT_EQ(config.cnn.network_selection, NetworkSelection::kBestTrainingRuns);
  config.base.iterations = 4;
  config.base.seed = 2;  // a run where an earlier network did better than the last (below)
  std::vector<std::vector<uint8_t>> blobs;
  CnnTrainCallbacks callbacks;
  callbacks.on_iteration = [&](const CnnIterationStats&, const std::vector<uint8_t>& blob) { blobs.push_back(blob); };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  ASSERT_TRUE(result.error.empty()) << result.error;
  ASSERT_EQ(result.history.size(), 4u);
  ASSERT_EQ(blobs.size(), 4u);

  // Each network's record from outside the trainer.
  struct Record {
    int successes = 0;
    double mean_cm = 0.0;
    std::vector<double> distance_cm;
  };
  std::vector<Record> records(4);
  for (int k = 0; k < 4; ++k) {
    Record& r = records[k];
    if (k < 3) {
      for (const CnnConditionIterationStats& c : result.history[k + 1].conditions) {
        r.distance_cm.push_back(c.cnn_distance_cm);
        r.successes += c.cnn_success ? 1 : 0;
      }
    } else {
      r.distance_cm = result.final_cnn_distance_cm;
      r.successes = result.final_cnn_successes;
    }
    ASSERT_EQ(r.distance_cm.size(), 4u);
    for (double d : r.distance_cm) r.mean_cm += d;
    r.mean_cm /= 4.0;
  }
  auto better = [](const Record& a, const Record& b) {
    return a.successes != b.successes ? a.successes > b.successes : a.mean_cm < b.mean_cm;
  };
  int expected = 0;
  for (int k = 1; k < 3; ++k)
    if (better(records[k], records[expected])) expected = k;
  if (!better(records[expected], records[3])) expected = 3;
  EXPECT_EQ(result.selected_iteration, expected);
  // Seed 2's iteration 2 network ended 54 cm from the targets on average, the last 76 cm: the
  // blobs are not the last iteration's.
  EXPECT_LT(expected, 3);
  EXPECT_EQ(result.selected_cnn_successes, records[expected].successes);
  EXPECT_EQ(result.selected_cnn_distance_cm, records[expected].distance_cm);
  EXPECT_TRUE(result.blob == blobs[expected]) << "the float blob is not iteration " << expected << "'s";
  for (int k = 0; k < 4; ++k)
    EXPECT_FALSE(better(records[k], records[expected])) << "iteration " << k << " did better";

  // The int8 blob: the deployed iteration's controllers, an int8 CNN.
  ValidatedBlob float_blob, int8_blob;
  load_blob_bytes(result.blob, &float_blob);
  load_blob_bytes(result.blob_int8, &int8_blob);
  ASSERT_EQ(float_blob.status, Status::kOk) << describe_blob_error(float_blob.error);
  ASSERT_EQ(int8_blob.status, Status::kOk) << describe_blob_error(int8_blob.error);
  EXPECT_STREQ(cnn_format_name(int8_blob.view), "int8");
  const TvlgView& a = float_blob.view.tvlg;
  const TvlgView& b = int8_blob.view.tvlg;
  ASSERT_EQ(a.conditions * a.horizon, b.conditions * b.horizon);
  const size_t floats = static_cast<size_t>(a.conditions) * a.horizon * tvlg_step_floats(a.state_dim, a.action_dim);
  EXPECT_TRUE(std::equal(a.steps, a.steps + floats, b.steps)) << "the int8 blob's controllers differ";
  EXPECT_GT(result.int8_action_error.samples, 0u);
}

// cnn.network_selection: best_float_and_int8_runs with cnn.selection_targets — each network's
// record counts its float and int8 runs at the vertices and at targets drawn over the square:
// the placements of all of them, then their mean distance. Every record is recomputed here by
// `gpsplace eval`'s function on the run's own networks (CnnTrainCallbacks::on_network), so the
// int8 runs are those of the blob the export makes. The extra runs change nothing the run
// learns from (the history is best_training_runs's to the bit), and the first iteration's
// untrained network has none in its round.
TEST(CnnTraining, BestFloatAndInt8RunsWithSelectionTargetsCountEveryRunOfTheNetwork) {
  const std::string dir = unique_temp("gpsplace_cnn_select_int8");
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "t.yaml", "  selection_targets: 3"),
                             "cnn.selection_targets");  // without a best_* selection
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "r.yaml",
                                                      "  network_selection: best_training_runs\n"
                                                      "  selection_rank: vertices_first"),
                             "cnn.selection_rank");  // without selection targets
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "v.yaml",
                                                      "  network_selection: best_training_runs\n"
                                                      "  selection_targets: 3\n  selection_rank: nearest"),
                             "cnn.selection_rank");
  auto tiny_with = [&](const std::string& lines) {
    CnnTrainConfig c = load_cnn_train_config(tiny_config_with_cnn_key(dir, "c.yaml", lines));
    c.base.iterations = 4;
    c.base.seed = 11;  // a run where the int8 and target runs change the choice (below)
    return c;
  };
  const CnnTrainConfig config = tiny_with("  network_selection: best_float_and_int8_runs\n  selection_targets: 3");
  ASSERT_EQ(config.cnn.network_selection, NetworkSelection::kBestFloatAndInt8Runs);
  ASSERT_EQ(config.cnn.selection_targets, 3);
  ASSERT_FALSE(config.cnn.selection_vertices_first);
  std::vector<std::vector<uint8_t>> float_blobs, int8_blobs;
  CnnTrainCallbacks callbacks;
  callbacks.on_network = [&](int, const std::vector<uint8_t>& f, const std::vector<uint8_t>& q) {
    float_blobs.push_back(f);
    int8_blobs.push_back(q);
  };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  const CnnTrainResult float_only = train_cnn_badmm(tiny_with("  network_selection: best_training_runs"), {});
  const CnnTrainConfig ranked_config = tiny_with(
      "  network_selection: best_float_and_int8_runs\n  selection_targets: 3\n  selection_rank: vertices_first");
  ASSERT_TRUE(ranked_config.cnn.selection_vertices_first);
  const CnnTrainResult vertices_first = train_cnn_badmm(ranked_config, {});
  ASSERT_TRUE(vertices_first.error.empty()) << vertices_first.error;
  ASSERT_TRUE(result.error.empty()) << result.error;
  ASSERT_TRUE(float_only.error.empty()) << float_only.error;
  ASSERT_EQ(result.history.size(), 4u);
  ASSERT_EQ(float_only.history.size(), 4u);
  ASSERT_EQ(int8_blobs.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    const CnnIterationStats& a = result.history[k];
    const CnnIterationStats& b = float_only.history[k];
    EXPECT_EQ(a.policy_loss_last, b.policy_loss_last) << "iteration " << k;
    EXPECT_EQ(a.policy_action_rms, b.policy_action_rms) << "iteration " << k;
    EXPECT_EQ(a.selection_targets_placed >= 0, k > 0) << "iteration " << k;
    EXPECT_EQ(b.selection_targets_placed, -1);
    ASSERT_EQ(a.conditions.size(), 4u);
    for (size_t m = 0; m < 4; ++m) {
      EXPECT_EQ(a.conditions[m].cnn_distance_cm, b.conditions[m].cnn_distance_cm) << k << " " << m;
      EXPECT_EQ(a.conditions[m].controller_distance_cm, b.conditions[m].controller_distance_cm) << k << " " << m;
      EXPECT_TRUE(std::isnan(b.conditions[m].cnn_int8_distance_cm));
      EXPECT_EQ(std::isnan(a.conditions[m].cnn_int8_distance_cm), k == 0) << k << " " << m;
    }
  }
  EXPECT_EQ(result.final_cnn_distance_cm, float_only.final_cnn_distance_cm);
  EXPECT_TRUE(float_only.final_cnn_int8_distance_cm.empty());
  EXPECT_TRUE(float_only.selection_targets.empty());

  // The targets: three, apart, inside the square of the four training targets, at its height.
  std::vector<Eigen::Vector3d> corners, targets;
  {
    sim::Plant plant(config.base.plant, config.base.task);
    for (int m = 0; m < plant.num_conditions(); ++m) corners.push_back(plant.condition(m).target);
  }
  ASSERT_EQ(result.selection_targets.size(), 3u);
  for (const auto& t : result.selection_targets) {
    targets.emplace_back(t[0], t[1], t[2]);
    for (int axis = 0; axis < 3; ++axis) {
      double lo = INFINITY, hi = -INFINITY;
      for (const Eigen::Vector3d& c : corners) lo = std::min(lo, c[axis]), hi = std::max(hi, c[axis]);
      EXPECT_GE(t[axis], lo - 1e-12);
      EXPECT_LE(t[axis], hi + 1e-12);
    }
  }
  EXPECT_GT((targets[0] - targets[1]).norm(), 1e-3);
  EXPECT_GT((targets[1] - targets[2]).norm(), 1e-3);

  // Each network's runs and record, from outside the trainer.
  auto runs_of = [&](const std::vector<uint8_t>& blob, bool at_targets) {
    ValidatedBlob loaded;
    load_blob_bytes(blob, &loaded);
    EXPECT_EQ(loaded.status, Status::kOk) << describe_blob_error(loaded.error);
    CnnEvalOptions options;
    if (at_targets) options.targets = targets;
    else options.conditions = {0, 1, 2, 3};
    return evaluate_cnn(loaded.view, config.base.plant, config.base.task, options).runs;
  };
  struct Record {
    int successes = 0, vertex_successes = 0;
    double mean_cm = 0.0;
    std::vector<double> int8_vertices_cm, float_targets_cm;
  };
  std::vector<Record> records(4);
  bool int8_differs = false;
  for (size_t k = 0; k < 4; ++k) {
    Record& r = records[k];
    int runs = 0;
    for (int group = 0; group < 4; ++group) {
      const bool int8 = group % 2 == 1, at_targets = group >= 2;
      for (const EvalRun& run : runs_of(int8 ? int8_blobs[k] : float_blobs[k], at_targets)) {
        r.successes += run.success ? 1 : 0;
        if (!at_targets) r.vertex_successes += run.success ? 1 : 0;
        r.mean_cm += run.placement_error_cm;
        ++runs;
        if (int8 && !at_targets) r.int8_vertices_cm.push_back(run.placement_error_cm);
        if (!int8 && at_targets) r.float_targets_cm.push_back(run.placement_error_cm);
      }
    }
    ASSERT_EQ(runs, 14);
    r.mean_cm /= runs;
    // The trainer's own records of network k: the next round's, or the final runs.
    const int placed = k < 3 ? result.history[k + 1].selection_record_placed : result.final_selection_record_placed;
    const double record_cm = k < 3 ? result.history[k + 1].selection_record_cm : result.final_selection_record_cm;
    EXPECT_EQ(placed, r.successes) << "network " << k;
    EXPECT_NEAR(record_cm, r.mean_cm, 1e-9) << "network " << k;
    if (k < 3) {
      const CnnIterationStats& round = result.history[k + 1];
      for (size_t m = 0; m < 4; ++m) {
        EXPECT_NEAR(round.conditions[m].cnn_int8_distance_cm, r.int8_vertices_cm[m], 1e-9) << k << " " << m;
        int8_differs = int8_differs || round.conditions[m].cnn_int8_distance_cm != round.conditions[m].cnn_distance_cm;
      }
      double mean = 0.0;
      for (double d : r.float_targets_cm) mean += d / 3.0;
      EXPECT_NEAR(round.selection_targets_cm, mean, 1e-4) << k;  // log.csv's %.4f is not at stake here
    } else {
      ASSERT_EQ(result.final_cnn_int8_distance_cm.size(), 4u);
      for (size_t m = 0; m < 4; ++m) EXPECT_NEAR(result.final_cnn_int8_distance_cm[m], r.int8_vertices_cm[m], 1e-9);
    }
  }
  EXPECT_TRUE(int8_differs) << "the int8 runs are the float runs";
  auto better = [](const Record& a, const Record& b) {
    return a.successes != b.successes ? a.successes > b.successes : a.mean_cm < b.mean_cm - 1e-9;
  };
  int expected = 0;
  for (int k = 1; k < 3; ++k)
    if (better(records[k], records[expected])) expected = k;
  if (!better(records[expected], records[3])) expected = 3;
  EXPECT_EQ(result.selected_iteration, expected);
  EXPECT_NE(result.selected_iteration, float_only.selected_iteration) << "the vertices' float runs alone choose alike";
  EXPECT_TRUE(result.blob == float_blobs[static_cast<size_t>(expected)]);
  EXPECT_TRUE(result.blob_int8 == int8_blobs[static_cast<size_t>(expected)]);
  ASSERT_EQ(result.selected_target_distance_cm.size(), 3u);
  for (size_t t = 0; t < 3; ++t)
    EXPECT_NEAR(result.selected_target_distance_cm[t], records[static_cast<size_t>(expected)].float_targets_cm[t], 1e-9);
  EXPECT_EQ(result.selected_target_int8_distance_cm.size(), 3u);

  // cnn.selection_rank: vertices_first — the same runs (the same history to the bit), ranked by
  // their placements at the vertices first, then over all, then by the mean distance.
  ASSERT_EQ(vertices_first.history.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(vertices_first.history[k].policy_loss_last, result.history[k].policy_loss_last) << k;
    EXPECT_EQ(vertices_first.history[k].selection_record_placed, result.history[k].selection_record_placed) << k;
  }
  auto better_at_vertices = [&](const Record& a, const Record& b) {
    return a.vertex_successes != b.vertex_successes ? a.vertex_successes > b.vertex_successes : better(a, b);
  };
  int ranked = 0;
  for (int k = 1; k < 3; ++k)
    if (better_at_vertices(records[k], records[ranked])) ranked = k;
  if (!better_at_vertices(records[ranked], records[3])) ranked = 3;
  EXPECT_EQ(vertices_first.selected_iteration, ranked);
  EXPECT_TRUE(vertices_first.blob == float_blobs[static_cast<size_t>(ranked)]);
  const int most_at_vertices =
      std::max_element(records.begin(), records.end(), [](const Record& a, const Record& b) {
        return a.vertex_successes < b.vertex_successes;
      })->vertex_successes;
  EXPECT_EQ(records[static_cast<size_t>(ranked)].vertex_successes, most_at_vertices);
}

// cnn.network_selection's rank of two networks' records: the placements over every run, then
// the mean distance; with cnn.selection_rank: vertices_first the placements at the training
// conditions (float and int8) first.
TEST(TrainingRunsRecord, PlacementsThenDistanceAndWithVerticesFirstTheVerticesBeforeTheTargets) {
  auto runs = [](std::vector<double> cm, std::vector<bool> placed) {
    NoiselessRuns r;
    r.distance_cm = std::move(cm);
    r.placed = std::move(placed);
    for (bool p : r.placed) r.successes += p ? 1 : 0;
    return r;
  };
  // a: all four vertices, one of two targets; b: three vertices, both targets.
  const TrainingRunsRecord a = training_runs_record(runs({0.5, 0.6, 0.7, 0.8}, {true, true, true, true}), {},
                                                    runs({0.6, 9.0}, {true, false}), {});
  const TrainingRunsRecord b = training_runs_record(runs({0.5, 0.6, 0.7, 3.0}, {true, true, true, false}), {},
                                                    runs({0.6, 0.7}, {true, true}), {});
  EXPECT_EQ(a.successes, 5);
  EXPECT_EQ(a.vertex_successes, 4);
  EXPECT_EQ(b.successes, 5);
  EXPECT_EQ(b.vertex_successes, 3);
  EXPECT_NEAR(a.mean_distance_cm, (0.5 + 0.6 + 0.7 + 0.8 + 0.6 + 9.0) / 6.0, 1e-12);
  // Pooled: five each, b nearer on average.
  EXPECT_TRUE(better_training_runs(b, a, false));
  EXPECT_FALSE(better_training_runs(a, b, false));
  // Vertices first: a's fourth vertex outranks b's second target.
  EXPECT_TRUE(better_training_runs(a, b, true));
  EXPECT_FALSE(better_training_runs(b, a, true));
  // Equal at the vertices, the targets decide, then the distance.
  const TrainingRunsRecord c = training_runs_record(runs({0.5, 0.6, 0.7, 0.8}, {true, true, true, true}), {},
                                                    runs({0.6, 0.7}, {true, true}), {});
  EXPECT_TRUE(better_training_runs(c, a, true));
  EXPECT_FALSE(better_training_runs(c, c, true));
  // int8 vertex runs count as vertices; a record without float vertex runs is never better.
  const TrainingRunsRecord d = training_runs_record(runs({0.5, 0.6, 0.7, 0.8}, {true, true, true, true}),
                                                    runs({0.5, 0.6, 0.7, 0.8}, {true, true, true, true}), {}, {});
  EXPECT_EQ(d.vertex_successes, 8);
  EXPECT_TRUE(better_training_runs(d, c, true));
  const TrainingRunsRecord none = training_runs_record({}, {}, runs({0.1}, {true}), {});
  EXPECT_TRUE(std::isinf(none.mean_distance_cm));
  EXPECT_FALSE(better_training_runs(none, training_runs_record(runs({0.1}, {true}), {}, {}, {}), true));
}

// cnn.int8_tuning.selection: training_runs chooses among the checked sets of weights by their
// int8 runs: the most placements, then the smaller gap, then the earlier step.
TEST(Int8TuningChoice, MostPlacementsThenTheSmallerGapThenTheEarlierStep) {
  auto candidate = [](size_t step, double gap, int placed) {
    Int8TuningCandidate c;
    c.step = step;
    c.rms_gap_rad = gap;
    c.placed = placed;
    c.runs = 4;
    return c;
  };
  EXPECT_EQ(best_int8_tuning_candidate({}), 0u);
  EXPECT_EQ(best_int8_tuning_candidate({candidate(0, 0.003, 3), candidate(50, 0.002, 3), candidate(100, 0.001, 2)}), 1u);
  EXPECT_EQ(best_int8_tuning_candidate({candidate(0, 0.003, 4), candidate(50, 0.002, 3), candidate(100, 0.001, 3)}), 0u);
  EXPECT_EQ(best_int8_tuning_candidate({candidate(0, 0.003, 2), candidate(50, 0.002, 2), candidate(100, 0.002, 2)}), 1u);
  EXPECT_EQ(best_int8_tuning_candidate({candidate(0, 0.003, 0), candidate(50, 0.004, 1)}), 1u);
  // cnn.selection_rank: vertices_first — the placements at the training conditions first.
  auto with_vertices = [&](size_t step, double gap, int placed, int at_conditions) {
    Int8TuningCandidate c = candidate(step, gap, placed);
    c.placed_at_conditions = at_conditions;
    return c;
  };
  const std::vector<Int8TuningCandidate> split = {with_vertices(0, 0.003, 5, 2), with_vertices(50, 0.002, 4, 3),
                                                  with_vertices(100, 0.001, 4, 3)};
  EXPECT_EQ(best_int8_tuning_candidate(split), 0u);
  EXPECT_EQ(best_int8_tuning_candidate(split, true), 2u);
  EXPECT_EQ(best_int8_tuning_candidate({with_vertices(0, 0.003, 4, 3), with_vertices(50, 0.002, 3, 3)}, true), 0u);
}

// cnn.int8_tuning.selection: training_runs — every checked set of the tuning's weights (the
// untuned first) is quantised and run in int8 at the vertices and the selection targets, and the
// exported int8 blob is the one best_int8_tuning_candidate names: `gpsplace eval`'s function on
// that blob repeats its record. Training and the float blob are smallest_gap's to the bit, and
// both rules see the same checkpoints (the smallest gap is smallest_gap's export).
TEST(CnnTraining, Int8TuningByTrainingRunsExportsTheCheckedWeightsThatPlacedMost) {
  const std::string dir = unique_temp("gpsplace_cnn_tuning_runs");
  std::filesystem::remove_all(dir);
  const std::string lines =
      "  int8_head_bits: 16\n  network_selection: best_training_runs\n  selection_targets: 2\n"
      "  int8_tuning: {steps: 20, learning_rate: 1.0e-4, batch_size: 16, check_every: 5, selection: ";
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "bad.yaml", lines + "nearest}"),
                             "cnn.int8_tuning.selection");
  const CnnTrainConfig config = load_cnn_train_config(tiny_config_with_cnn_key(dir, "r.yaml", lines + "training_runs}"));
  const CnnTrainConfig by_gap = load_cnn_train_config(tiny_config_with_cnn_key(dir, "g.yaml", lines + "smallest_gap}"));
  ASSERT_TRUE(config.cnn.int8_tuning_by_training_runs);
  ASSERT_FALSE(by_gap.cnn.int8_tuning_by_training_runs);
  const CnnTrainResult result = train_cnn_badmm(config, {});
  const CnnTrainResult plain = train_cnn_badmm(by_gap, {});
  ASSERT_TRUE(result.error.empty()) << result.error;
  ASSERT_TRUE(result.int8_error.empty()) << result.int8_error;
  ASSERT_TRUE(plain.int8_error.empty()) << plain.int8_error;
  EXPECT_TRUE(result.blob == plain.blob);
  EXPECT_TRUE(plain.int8_tuning_candidates.empty());

  const std::vector<Int8TuningCandidate>& candidates = result.int8_tuning_candidates;
  ASSERT_EQ(candidates.size(), 5u);
  for (size_t i = 0; i < candidates.size(); ++i) {
    EXPECT_EQ(candidates[i].step, 5 * i);
    EXPECT_EQ(candidates[i].runs, 6) << "4 vertices and 2 selection targets";
  }
  EXPECT_DOUBLE_EQ(candidates[0].rms_gap_rad, std::sqrt(result.int8_tuning.initial_mean_squared_gap));
  const Int8TuningCandidate& chosen = candidates[best_int8_tuning_candidate(candidates)];
  EXPECT_EQ(result.int8_tuning.best_step, chosen.step);
  EXPECT_DOUBLE_EQ(std::sqrt(result.int8_tuning.final_mean_squared_gap), chosen.rms_gap_rad);
  const auto smallest_gap = std::min_element(
      candidates.begin(), candidates.end(),
      [](const Int8TuningCandidate& a, const Int8TuningCandidate& b) { return a.rms_gap_rad < b.rms_gap_rad; });
  EXPECT_EQ(plain.int8_tuning.best_step, smallest_gap->step);
  EXPECT_EQ(result.blob_int8 == plain.blob_int8, chosen.step == smallest_gap->step);
  // The tiny run places nothing and its tuning lowers the gap (0.0083 -> 0.0077 rad here), so a
  // tuned set is exported and the check below is of a re-quantised network, not the calibrated.
  EXPECT_GT(chosen.step, 0u);

  // The exported int8 blob's runs, from outside the trainer.
  ValidatedBlob loaded;
  load_blob_bytes(result.blob_int8, &loaded);
  ASSERT_EQ(loaded.status, Status::kOk) << describe_blob_error(loaded.error);
  ASSERT_EQ(result.selection_targets.size(), 2u);
  CnnEvalOptions at_vertices, at_targets;
  at_vertices.conditions = {0, 1, 2, 3};
  for (const auto& t : result.selection_targets) at_targets.targets.emplace_back(t[0], t[1], t[2]);
  int placed = 0, placed_at_vertices = 0, runs = 0;
  double sum_cm = 0.0;
  for (const CnnEvalOptions* options : {&at_vertices, &at_targets}) {
    for (const EvalRun& run : evaluate_cnn(loaded.view, config.base.plant, config.base.task, *options).runs) {
      placed += run.success ? 1 : 0;
      if (options == &at_vertices) placed_at_vertices += run.success ? 1 : 0;
      sum_cm += run.placement_error_cm;
      ++runs;
    }
  }
  ASSERT_EQ(runs, 6);
  EXPECT_EQ(placed, chosen.placed);
  EXPECT_EQ(placed_at_vertices, chosen.placed_at_conditions);
  EXPECT_NEAR(sum_cm / runs, chosen.mean_distance_cm, 1e-9);
  EXPECT_TRUE(chosen.blob == result.blob_int8);

  // `gpsplace train --keep-networks` writes every candidate's int8 blob; the chosen one is the
  // exported policy_int8.blob byte for byte.
  const std::string out = dir + "/cli";
  const CommandResult train = run(std::string(GPSPLACE_CLI) + " train --keep-networks --config " + dir +
                                  "/r.yaml --out " + out);
  ASSERT_EQ(train.exit_code, 0) << train.out;
  EXPECT_NE(train.out.find("<- exported"), std::string::npos) << train.out;
  for (const Int8TuningCandidate& c : candidates) {
    char name[64];
    std::snprintf(name, sizeof name, "/networks/int8_tuning_step_%04zu.blob", c.step);
    EXPECT_EQ(read_text(out + name) == read_text(out + "/policy_int8.blob"), c.step == chosen.step) << name;
  }
}

// cnn.network_selection: weight_average — the blobs hold the mean of the last K policy steps'
// networks: every float weight and bias of the float blob is the mean of the last K
// iterations' blobs' (the tiny config folds nothing into the weights, and the section's layouts
// are permutations), the controllers are the last iteration's, and the summary's record is the
// mean network's own noiseless runs, not the last network's.
TEST(CnnTraining, WeightAverageDeploysTheMeanOfTheLastPolicyStepsNetworks) {
  const std::string dir = unique_temp("gpsplace_cnn_average");
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "k.yaml", "  weight_average_networks: 3"),
                             "cnn.weight_average_networks");  // without network_selection: weight_average
  expect_config_error_naming(
      tiny_config_with_cnn_key(dir, "k1.yaml", "  network_selection: weight_average\n  weight_average_networks: 1"),
      "cnn.weight_average_networks");
  expect_config_error_naming(
      tiny_config_with_cnn_key(dir, "r.yaml", "  network_selection: weight_average\n  refit_joint_normalisation: true"),
      "cnn.network_selection");
  CnnTrainConfig config = load_cnn_train_config(
      tiny_config_with_cnn_key(dir, "avg.yaml", "  network_selection: weight_average\n  weight_average_networks: 2"));
  ASSERT_EQ(config.cnn.network_selection, NetworkSelection::kWeightAverage);
  ASSERT_EQ(config.cnn.weight_average_networks, 2);
  config.base.iterations = 3;
  std::vector<std::vector<uint8_t>> blobs;
  CnnTrainCallbacks callbacks;
  callbacks.on_iteration = [&](const CnnIterationStats&, const std::vector<uint8_t>& blob) { blobs.push_back(blob); };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  ASSERT_TRUE(result.error.empty()) << result.error;
  ASSERT_EQ(blobs.size(), 3u);
  EXPECT_EQ(result.averaged_networks, 2);
  EXPECT_EQ(result.selected_iteration, 2);

  ValidatedBlob mean, a, b, last_int8;
  load_blob_bytes(result.blob, &mean);
  load_blob_bytes(blobs[1], &a);
  load_blob_bytes(blobs[2], &b);
  load_blob_bytes(result.blob_int8, &last_int8);
  for (const ValidatedBlob* v : {&mean, &a, &b, &last_int8}) ASSERT_EQ(v->status, Status::kOk) << describe_blob_error(v->error);
  const CnnDims& d = mean.view.cnn.dims;
  const uint64_t weights[kCnnLayerCount] = {cnn_conv1_weight_count(d), cnn_conv2_weight_count(d),
                                            cnn_fc1_weight_count(d), cnn_fc2_weight_count(d),
                                            cnn_fc3_weight_count(d)};
  const uint32_t biases[kCnnLayerCount] = {d.conv1_channels, d.conv2_channels, d.fc1_outputs, d.fc2_outputs,
                                           d.action_dim};
  double largest_change = 0.0;  // between the two averaged networks: the mean is not one of them
  for (uint32_t l = 0; l < kCnnLayerCount; ++l) {
    const CnnLayerView& m = mean.view.cnn.layers[l];
    const CnnLayerView& x = a.view.cnn.layers[l];
    const CnnLayerView& y = b.view.cnn.layers[l];
    for (uint64_t i = 0; i < weights[l]; ++i) {
      ASSERT_NEAR(m.weights_f32[i], 0.5 * (x.weights_f32[i] + y.weights_f32[i]), 1e-6) << "layer " << l << " weight " << i;
      largest_change = std::max(largest_change, std::abs(static_cast<double>(x.weights_f32[i]) - y.weights_f32[i]));
    }
    for (uint32_t i = 0; i < biases[l]; ++i) {
      ASSERT_NEAR(m.bias_f32[i], 0.5 * (x.bias_f32[i] + y.bias_f32[i]), 1e-6) << "layer " << l << " bias " << i;
    }
  }
  EXPECT_GT(largest_change, 1e-4);
  // The controllers are the last iteration's, in both blobs.
  const TvlgView& t = mean.view.tvlg;
  const size_t floats = static_cast<size_t>(t.conditions) * t.horizon * tvlg_step_floats(t.state_dim, t.action_dim);
  EXPECT_TRUE(std::equal(t.steps, t.steps + floats, b.view.tvlg.steps));
  EXPECT_TRUE(std::equal(t.steps, t.steps + floats, last_int8.view.tvlg.steps));
  // The record is the mean network's: its runs end elsewhere than the last network's.
  ASSERT_EQ(result.selected_cnn_distance_cm.size(), 4u);
  EXPECT_NE(result.selected_cnn_distance_cm, result.final_cnn_distance_cm);
}

TEST(CnnTraining, ReplayWindowSetsThePolicyStepsTrainingSet) {
  const CnnTrainConfig config = two_round_replay_config("gpsplace_cnn_replay", 3);
  const CnnTrainResult result = train_cnn_badmm(config, {});
  ASSERT_TRUE(result.error.empty()) << result.error;
  ASSERT_EQ(result.history.size(), 3u);
  EXPECT_EQ(result.history[0].policy_set_size, 160);
  EXPECT_EQ(result.history[1].policy_set_size, 320);
  EXPECT_EQ(result.history[2].policy_set_size, 320);
  for (const CnnIterationStats& s : result.history) {
    EXPECT_GT(s.policy_target_rms, 0.0);
    EXPECT_LE(s.policy_target_rms, config.base.max_increment);  // targets are clamped to the limit
    EXPECT_TRUE(std::isfinite(s.policy_action_rms));
  }
}

// The policy step's record names every sample's condition, sample, time step and round; with
// precision_weighting: isotropic every precision is the same multiple of the identity.
TEST(CnnTraining, PolicyStepRecordAndIsotropicWeighting) {
  CnnTrainConfig config = two_round_replay_config("gpsplace_cnn_record", 2);
  config.cnn.precision_weighting = PrecisionWeighting::kIsotropic;
  std::vector<int> iterations;
  CnnTrainCallbacks callbacks;
  callbacks.on_policy_step = [&](const PolicyStepRecord& r) {
    iterations.push_back(r.iteration);
    ASSERT_NE(r.set, nullptr);
    const cnn::PolicyTrainingSet& set = *r.set;
    ASSERT_EQ(r.condition.size(), set.count);
    ASSERT_EQ(r.sample.size(), set.count);
    ASSERT_EQ(r.time_step.size(), set.count);
    ASSERT_EQ(r.round.size(), set.count);
    const size_t dU = config.cnn.architecture.action_dim;
    const float scale = set.precision[0];
    EXPECT_GT(scale, 0.0f);
    int rounds_seen[2] = {0, 0};
    for (size_t i = 0; i < set.count; ++i) {
      EXPECT_EQ(r.time_step[i], static_cast<int>(i % 20));  // T = 20, samples stored whole
      EXPECT_GE(r.condition[i], 0);
      EXPECT_LT(r.condition[i], 4);
      ASSERT_GE(r.round[i], 0);
      ASSERT_LE(r.round[i], r.iteration);
      ++rounds_seen[r.round[i]];
      if (i > 0) {
        EXPECT_GE(r.round[i], r.round[i - 1]);  // this round first
      }
      for (size_t a = 0; a < dU; ++a) {
        for (size_t b = 0; b < dU; ++b) {
          EXPECT_EQ(set.precision[(i * dU + a) * dU + b], a == b ? scale : 0.0f);
        }
      }
    }
    EXPECT_EQ(rounds_seen[0], 160);
    EXPECT_EQ(rounds_seen[1], r.iteration == 0 ? 0 : 160);
  };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  ASSERT_TRUE(result.error.empty()) << result.error;
  EXPECT_EQ(iterations, (std::vector<int>{0, 1}));
  for (const CnnIterationStats& s : result.history) {
    EXPECT_GT(s.policy_fresh_rms, 0.0);
    EXPECT_TRUE(std::isfinite(s.policy_fresh_rms));
  }
}

// cnn.late_step_weight: after the isotropic weighting, precision i is s I times the ramp
// (1 + (W - 1) t / 19) / (1 + (W - 1) / 2): the last step W times the first, mean 1.
TEST(CnnTraining, LateStepWeightRampsThePolicyStepOverTheHorizon) {
  CnnTrainConfig config = two_round_replay_config("gpsplace_cnn_late", 1);
  config.cnn.precision_weighting = PrecisionWeighting::kIsotropic;
  config.cnn.late_step_weight = 4.0;
  int steps = 0;
  CnnTrainCallbacks callbacks;
  callbacks.on_policy_step = [&](const PolicyStepRecord& r) {
    ++steps;
    ASSERT_NE(r.set, nullptr);
    const cnn::PolicyTrainingSet& set = *r.set;
    const size_t dU = config.cnn.architecture.action_dim;
    ASSERT_EQ(r.time_step.size(), set.count);
    ASSERT_EQ(r.time_step[0], 0);
    const double first = set.precision[0];  // s times the ramp's w(0) = 1 / 2.5
    EXPECT_GT(first, 0.0);
    double mean = 0.0;
    for (size_t i = 0; i < set.count; ++i) {
      const double w = (1.0 + 3.0 * r.time_step[i] / 19.0) / 2.5;
      for (size_t a = 0; a < dU; ++a) {
        for (size_t b = 0; b < dU; ++b) {
          const float q = set.precision[(i * dU + a) * dU + b];
          if (a == b) {
            EXPECT_NEAR(q, first * w / 0.4, 1e-5 * first) << i;
          } else {
            EXPECT_EQ(q, 0.0f);
          }
        }
      }
      mean += set.precision[i * dU * dU] / set.count;
    }
    EXPECT_NEAR(mean, first / 0.4, 1e-5 * first);  // mean 1 over the steps: s itself
  };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  ASSERT_TRUE(result.error.empty()) << result.error;
  EXPECT_EQ(steps, 1);
  // The key: 1 (off) by default, a range error names it.
  EXPECT_EQ(load_cnn_train_config(tiny_config(unique_temp("gpsplace_cnn_late"), 16)).cnn.late_step_weight, 1.0);
  EXPECT_EQ(load_cnn_train_config(tiny_config_with_cnn_key(unique_temp("gpsplace_cnn_late"), "c.yaml",
                                                           "  late_step_weight: 3.5"))
                .cnn.late_step_weight,
            3.5);
  expect_config_error_naming(
      tiny_config_with_cnn_key(unique_temp("gpsplace_cnn_late"), "c.yaml", "  late_step_weight: 0.5"),
      "cnn.late_step_weight");
}

// cnn.perturbed_states: per_step simulator states after every visited one join the policy
// step, after all visited states (the dual step reads the visited ones by offset), flagged in
// the record, with the sample and time step they were drawn around.
TEST(CnnTraining, PerturbedStatesJoinThePolicyStepAfterTheVisitedOnes) {
  CnnTrainConfig config = two_round_replay_config("gpsplace_cnn_perturbed", 2);
  config.cnn.perturbed_states = PerturbedStateConfig{2, 0.01, 0.05};
  int steps = 0;
  CnnTrainCallbacks callbacks;
  callbacks.on_policy_step = [&](const PolicyStepRecord& r) {
    ++steps;
    ASSERT_NE(r.set, nullptr);
    ASSERT_EQ(r.perturbed.size(), r.set->count);
    const size_t visited = r.iteration == 0 ? 160 : 320;  // rounds in the replay window × 160
    ASSERT_EQ(r.set->count, 3 * visited);
    for (size_t i = 0; i < r.set->count; ++i) {
      ASSERT_EQ(r.perturbed[i], i < visited ? 0 : 1) << i;
      if (i >= visited) {
        // Per condition, per round (oldest first), per sample: T = 20 steps × 2 copies.
        const size_t k = i - visited, rounds = visited / 160, within_round = k % 80;
        EXPECT_EQ(r.condition[i], static_cast<int>(k / (80 * rounds))) << i;
        EXPECT_EQ(r.round[i], static_cast<int>(rounds - 1 - k / 80 % rounds)) << i;
        EXPECT_EQ(r.sample[i], static_cast<int>(within_round / 40)) << i;
        EXPECT_EQ(r.time_step[i], static_cast<int>(within_round % 40 / 2)) << i;
      }
    }
    // The network sees a perturbed state's own image, not its visited state's.
    const size_t image_bytes = 16 * 16 * 3;
    const uint8_t* first_visited = r.set->images.data();
    const uint8_t* first_perturbed = r.set->images.data() + visited * image_bytes;
    EXPECT_NE(std::vector<uint8_t>(first_visited, first_visited + image_bytes),
              std::vector<uint8_t>(first_perturbed, first_perturbed + image_bytes));
  };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  ASSERT_TRUE(result.error.empty()) << result.error;
  EXPECT_EQ(steps, 2);
  ASSERT_EQ(result.history.size(), 2u);
  EXPECT_EQ(result.history[0].policy_set_size, 480);
  EXPECT_EQ(result.history[1].policy_set_size, 960);
}

// cnn.shifted_states: every kept episode, carried to a drawn target between the vertices, joins
// the policy step after the visited states, with its source's condition, sample and time step,
// the arm elsewhere, and a label that moves the object's points as the source's label moves them
// at the source (the label is the controller's action mapped through the point Jacobians).
TEST(CnnTraining, ShiftedStatesJoinThePolicyStepWithTheirLabelsMapped) {
  CnnTrainConfig config = two_round_replay_config("gpsplace_cnn_shifted", 1);
  config.cnn.shifted_states = ShiftedStateConfig{1, 0.0};
  const sim::Plant plant(config.base.plant, config.base.task);
  const int n = plant.dofs();
  const size_t J = 12, dU = 6, visited = 160;  // 4 conditions × 2 kept samples × T = 20
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  auto vec = [](const float* p, int size) {
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) v[i] = p[i];
    return v;
  };
  int steps = 0;
  CnnTrainCallbacks callbacks;
  callbacks.on_policy_step = [&](const PolicyStepRecord& r) {
    ++steps;
    ASSERT_NE(r.set, nullptr);
    ASSERT_GE(r.set->count, visited + visited * 9 / 10);  // a few states may be out of reach
    ASSERT_LE(r.set->count, 2 * visited);
    size_t moved_alike = 0;
    for (size_t i = visited; i < r.set->count; ++i) {
      ASSERT_EQ(r.perturbed[i], 1) << i;
      const size_t v = static_cast<size_t>(r.condition[i] * 40 + r.sample[i] * 20 + r.time_step[i]);
      ASSERT_EQ(r.condition[v], r.condition[i]);
      ASSERT_EQ(r.sample[v], r.sample[i]);
      ASSERT_EQ(r.time_step[v], r.time_step[i]);
      const Eigen::VectorXd q_v = vec(&r.set->joint_info[v * J], n), q_i = vec(&r.set->joint_info[i * J], n);
      const Eigen::VectorXd u_v = vec(&r.set->target_action[v * dU], n), u_i = vec(&r.set->target_action[i * dU], n);
      EXPECT_GT((q_i - q_v).cwiseAbs().maxCoeff(), 1e-3) << i;
      const std::vector<Eigen::Vector3d> a0 = plant.observe_at(q_v, zero).points,
                                         a1 = plant.observe_at(q_v + u_v, zero).points,
                                         b0 = plant.observe_at(q_i, zero).points,
                                         b1 = plant.observe_at(q_i + u_i, zero).points;
      bool alike = true;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d visited_move = a1[k] - a0[k], shifted_move = b1[k] - b0[k];
        alike = alike && (shifted_move - visited_move).norm() < 1e-4 + 0.05 * visited_move.norm();
      }
      moved_alike += alike;
    }
    // Every label, but where the clamp to max_increment cut the mapped one.
    EXPECT_GE(moved_alike, (r.set->count - visited) * 95 / 100);
  };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  ASSERT_TRUE(result.error.empty()) << result.error;
  EXPECT_EQ(steps, 1);
  // The keys: off by default, read from the config, an unknown key and a range error named.
  EXPECT_EQ(load_cnn_train_config(tiny_config(unique_temp("gpsplace_cnn_shifted"), 16)).cnn.shifted_states.per_episode,
            0);
  const CnnTrainConfig read = load_cnn_train_config(tiny_config_with_cnn_key(
      unique_temp("gpsplace_cnn_shifted"), "c.yaml", "  shifted_states: {per_episode: 3, margin: 0.01}"));
  EXPECT_EQ(read.cnn.shifted_states.per_episode, 3);
  EXPECT_EQ(read.cnn.shifted_states.margin, 0.01);
  expect_config_error_naming(tiny_config_with_cnn_key(unique_temp("gpsplace_cnn_shifted"), "c.yaml",
                                                      "  shifted_states: {per_episode: -1}"),
                             "cnn.shifted_states.per_episode");
  expect_config_error_naming(tiny_config_with_cnn_key(unique_temp("gpsplace_cnn_shifted"), "c.yaml",
                                                      "  shifted_states: {copies: 1}"),
                             "cnn.shifted_states.copies");
}

// cnn.cross_condition_states: this round's visited states of each condition a, seen in every
// other condition's scene (5 is clamped to M - 1 = 3), join the policy step after everything
// else, labelled for that other condition: the same robot input as the visited state, another
// image, another target action.
TEST(CnnTraining, CrossConditionStatesAreVisitedStatesInAnotherConditionsScene) {
  CnnTrainConfig config = two_round_replay_config("gpsplace_cnn_cross", 2);
  config.cnn.cross_condition_states = 5;
  constexpr size_t kPerCondition = 2 * 20;  // kept samples x T of this round
  const size_t image_bytes = 16 * 16 * 3, J = 12, dU = 6;
  int steps = 0;
  CnnTrainCallbacks callbacks;
  callbacks.on_policy_step = [&](const PolicyStepRecord& r) {
    ++steps;
    ASSERT_NE(r.set, nullptr);
    const size_t visited = r.iteration == 0 ? 160 : 320;
    ASSERT_EQ(r.set->count, visited + 3 * 160);
    size_t other_targets = 0;
    for (size_t k = 0; k < 3 * 160; ++k) {
      const size_t i = visited + k, a = k / (3 * kPerCondition), s = k % (3 * kPerCondition) / 60,
                   t = k % 60 / 3;
      ASSERT_EQ(r.perturbed[i], 1) << i;
      EXPECT_NE(r.condition[i], static_cast<int>(a)) << i;
      EXPECT_EQ(r.sample[i], static_cast<int>(s)) << i;
      EXPECT_EQ(r.time_step[i], static_cast<int>(t)) << i;
      if (k % 3 == 0) {  // the three copies of one state go to the three other conditions
        EXPECT_EQ(r.condition[i] + r.condition[i + 1] + r.condition[i + 2], 0 + 1 + 2 + 3 - static_cast<int>(a)) << i;
      }
      const size_t v = a * kPerCondition + s * 20 + t;  // this round's visited state (a, s, t)
      ASSERT_EQ(r.condition[v], static_cast<int>(a));
      for (size_t j = 0; j < J; ++j) EXPECT_EQ(r.set->joint_info[i * J + j], r.set->joint_info[v * J + j]) << i;
      EXPECT_NE(std::vector<uint8_t>(r.set->images.begin() + i * image_bytes, r.set->images.begin() + (i + 1) * image_bytes),
                std::vector<uint8_t>(r.set->images.begin() + v * image_bytes, r.set->images.begin() + (v + 1) * image_bytes))
          << i;
      bool differs = false;
      for (size_t u = 0; u < dU; ++u) differs |= r.set->target_action[i * dU + u] != r.set->target_action[v * dU + u];
      other_targets += differs;
    }
    EXPECT_GT(other_targets, 3 * 160 * 9 / 10);
  };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  ASSERT_TRUE(result.error.empty()) << result.error;
  EXPECT_EQ(steps, 2);
  // The key: off by default, a range error names it.
  EXPECT_EQ(load_cnn_train_config(tiny_config(unique_temp("gpsplace_cnn_cross"), 16)).cnn.cross_condition_states, 0);
  expect_config_error_naming(
      tiny_config_with_cnn_key(unique_temp("gpsplace_cnn_cross"), "c.yaml", "  cross_condition_states: -1"),
      "cnn.cross_condition_states");
}

// sampling.label_runs: per condition and round that many more CNN episodes join the policy
// step only: after the kept visited states of every round (the dual step reads this round's by
// offset) and before the perturbed states, numbered after the round's kept samples; the kept
// trajectories (Table IV) do not change, the sample count of the learning curve includes them.
TEST(CnnTraining, LabelOnlyCnnRunsJoinOnlyThePolicyStep) {
  CnnTrainConfig config = two_round_replay_config("gpsplace_cnn_label_runs", 2);
  config.sampling.label_runs = 2;
  config.cnn.perturbed_states = PerturbedStateConfig{1, 0.01, 0.05};
  const int kept_per_condition = config.base.samples_per_condition - 1;  // ε-greedy keeps N − 1
  ASSERT_EQ(kept_per_condition, 2);
  int steps = 0;
  CnnTrainCallbacks callbacks;
  callbacks.on_policy_step = [&](const PolicyStepRecord& r) {
    ++steps;
    ASSERT_NE(r.set, nullptr);
    const size_t rounds = r.iteration == 0 ? 1 : 2;
    const size_t kept = 160 * rounds, label = 160 * rounds;  // 4 conditions × 2 episodes × T = 20
    ASSERT_EQ(r.set->count, 2 * (kept + label));             // one perturbed state per visited one
    for (size_t i = 0; i < kept + label; ++i) {
      ASSERT_EQ(r.perturbed[i], 0) << i;
      if (i < kept) {
        EXPECT_LT(r.sample[i], kept_per_condition) << i;
      } else {
        // Per condition, per round (oldest first): 2 label-only episodes after the 2 kept ones.
        const size_t k = i - kept;
        EXPECT_EQ(r.condition[i], static_cast<int>(k / (40 * rounds))) << i;
        EXPECT_EQ(r.round[i], static_cast<int>(rounds - 1 - k / 40 % rounds)) << i;
        EXPECT_EQ(r.sample[i], kept_per_condition + static_cast<int>(k % 40 / 20)) << i;
        EXPECT_EQ(r.time_step[i], static_cast<int>(k % 20)) << i;
      }
    }
    for (size_t i = kept + label; i < r.set->count; ++i) ASSERT_EQ(r.perturbed[i], 1) << i;
    // Label-only perturbed states are drawn around the label-only samples too.
    int around_label_only = 0;
    for (size_t i = kept + label; i < r.set->count; ++i) around_label_only += r.sample[i] >= kept_per_condition;
    EXPECT_EQ(around_label_only, static_cast<int>(label));
  };
  const CnnTrainResult result = train_cnn_badmm(config, callbacks);
  ASSERT_TRUE(result.error.empty()) << result.error;
  EXPECT_EQ(steps, 2);
  ASSERT_EQ(result.history.size(), 2u);
  for (const CnnIterationStats& s : result.history) {
    EXPECT_EQ(s.counts.total(), 4 * kept_per_condition);  // Table IV's kept trajectories
    EXPECT_EQ(s.label_only, 8);
    for (const CnnConditionIterationStats& c : s.conditions) EXPECT_EQ(c.label_only, 2);
  }
  EXPECT_EQ(result.history[0].trajectories_after, 16);
  EXPECT_EQ(result.history[1].trajectories_before, 16);
  EXPECT_EQ(result.history[1].trajectories_after, 32);
  EXPECT_EQ(result.label_only, 16);
  EXPECT_EQ(result.counts.total(), 16);
  EXPECT_EQ(result.history[0].policy_set_size, 640);
  EXPECT_EQ(result.history[1].policy_set_size, 1280);
}

// `gpsplace train --config CONFIG --out RUN`, then per blob of the run (float, int8): it
// validates with its CNN sections and `gpsplace eval --policy cnn` gives a finite placement error
// for each of the 4 conditions. Returns the blobs' CNN dims (empty after a failure).
std::vector<CnnDims> train_and_evaluate_cnn_blobs(const std::string& config, const std::string& run_dir) {
  std::vector<CnnDims> dims;
  const CommandResult train = run(std::string(GPSPLACE_CLI) + " train --config " + config + " --out " + run_dir);
  EXPECT_EQ(train.exit_code, 0) << train.out;
  if (train.exit_code != 0) return {};
  for (const char* name : {"policy.blob", "policy_int8.blob"}) {
    ValidatedBlob blob;
    std::string message;
    const bool read = read_blob_file(run_dir + "/" + name, &blob, &message);
    EXPECT_TRUE(read) << message;
    EXPECT_EQ(blob.status, Status::kOk) << describe_blob_error(blob.error);
    EXPECT_TRUE(blob.view.has_cnn) << name;
    if (!read || blob.status != Status::kOk || !blob.view.has_cnn) return {};
    dims.push_back(blob.view.cnn.dims);
    const bool int8 = std::string(name) == "policy_int8.blob";
    const CommandResult eval = run(std::string(GPSPLACE_CLI) + " eval --config " + config + " --policy cnn --json --blob " +
                                   run_dir + "/" + name + " --quant " + (int8 ? "int8" : "float"));
    EXPECT_EQ(eval.exit_code, 0) << eval.out;
    if (eval.exit_code != 0) return {};
    const nlohmann::json j = nlohmann::json::parse(eval.out);
    EXPECT_EQ(j["runs"].size(), 4u);
    for (const auto& r : j["runs"]) EXPECT_TRUE(std::isfinite(r["placement_error_cm"].get<double>()));
  }
  return dims;
}

// cnn.image_features: flatten (Table I, the default) or soft_argmax; a soft-argmax network
// trains, exports float and int8 blobs that say so, and runs in eval.
TEST(CnnTrainConfig, ImageFeaturesKeyAndASoftArgmaxRun) {
  const std::string dir = unique_temp("gpsplace_cnn_features");
  std::filesystem::remove_all(dir);
  auto with_cnn_key = [&](const std::string& line) { return tiny_config_with_cnn_key(dir, "f.yaml", line); };
  EXPECT_FALSE(load_cnn_train_config(tiny_config(dir, 16)).cnn.architecture.soft_argmax);
  expect_config_error_naming(with_cnn_key("  image_features: corners"), "cnn.image_features");
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).cnn.softmax_gain, 1.0);
  expect_config_error_naming(with_cnn_key("  softmax_gain: 0"), "cnn.softmax_gain");
  const std::string config = with_cnn_key("  image_features: soft_argmax\n  softmax_gain: 5");
  EXPECT_TRUE(load_cnn_train_config(config).cnn.architecture.soft_argmax);
  EXPECT_EQ(load_cnn_train_config(config).cnn.softmax_gain, 5.0);
  const std::vector<CnnDims> dims = train_and_evaluate_cnn_blobs(config, dir + "/run");
  ASSERT_EQ(dims.size(), 2u);
  for (const CnnDims& d : dims) EXPECT_EQ(d.image_features, kCnnFeaturesSoftArgmax);
  const nlohmann::json s = nlohmann::json::parse(read_text(dir + "/run/summary.json"));
  EXPECT_EQ(s["architecture"]["image_features"], "soft_argmax");
}

// The joint-space interpolation floor (experiments/interpolation_floor.cpp): zero at the
// vertices (the blend is the vertex's own inserted pose), above zero between them, a clear
// error for a file that is not "x, y, z" lines or a config whose targets are not a rectangle.
TEST(InterpolationFloor, IsZeroAtTheVerticesAndNotBetweenThem) {
  const std::string dir = unique_temp("gpsplace_floor");
  std::filesystem::create_directories(dir);
  const std::string points = dir + "/points.txt";
  std::ofstream(points) << "# m\n-0.60, -0.06, 0.17\n-0.80, -0.26, 0.17\n-0.70, -0.16, 0.17\n";
  const std::string tool = std::string(GPSPLACE_INTERPOLATION_FLOOR) + " --config " GPSPLACE_SOURCE_DIR
                           "/host/configs/peg_cnn_fast_softargmax.yaml --targets ";
  const CommandResult r = run("(" + tool + points + " 2>/dev/null)");  // stdout only: the CSV
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::istringstream lines(r.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "x,y,z,floor_mm,ik_residual_mm");
  std::vector<double> floor_mm;
  while (std::getline(lines, line)) {
    double x, y, z, f, residual;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &x, &y, &z, &f, &residual), 5) << line;
    EXPECT_LT(residual, 0.01) << line;  // the IK reaches every target
    floor_mm.push_back(f);
  }
  ASSERT_EQ(floor_mm.size(), 3u);
  EXPECT_LT(floor_mm[0], 0.01);
  EXPECT_LT(floor_mm[1], 0.01);
  EXPECT_GT(floor_mm[2], 1.0);  // the centre: the blend of four poses is not the pose of the blend
  // The default peg layout's 4 targets are not the corners of a rectangle: refused.
  std::istringstream shipped(read_text(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_softargmax.yaml"));
  std::string text;
  while (std::getline(shipped, line)) {
    if (line.find("layout:") == std::string::npos && line.find("square_") == std::string::npos) text += line + "\n";
  }
  const std::string no_square = dir + "/no_square.yaml";
  std::ofstream(no_square) << text;
  const CommandResult not_square = run(std::string(GPSPLACE_INTERPOLATION_FLOOR) + " --config " + no_square +
                                       " --targets " + points);
  EXPECT_EQ(not_square.exit_code, 2);
  EXPECT_NE(not_square.out.find("not the corners of an x-y rectangle"), std::string::npos) << not_square.out;
  std::ofstream(points) << "-0.60; -0.06\n";
  const CommandResult bad = run(tool + points);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("not \"x, y, z\""), std::string::npos) << bad.out;
}

// cnn.linear_skip: off by default, a non-boolean names the key; on, the run trains S and the
// blobs hold the folded network (FC2 wider by 2 dU, no other change), which eval runs.
TEST(CnnTrainConfig, LinearSkipKeyAndARun) {
  const std::string dir = unique_temp("gpsplace_cnn_skip");
  std::filesystem::remove_all(dir);
  auto with_cnn_key = [&](const std::string& line) { return tiny_config_with_cnn_key(dir, "s.yaml", line); };
  EXPECT_FALSE(load_cnn_train_config(tiny_config(dir, 16)).cnn.architecture.linear_skip);
  expect_config_error_naming(with_cnn_key("  linear_skip: 3"), "cnn.linear_skip");
  const std::string config = with_cnn_key("  image_features: soft_argmax\n  linear_skip: true");
  const gpsplace::cnn::CnnArchitecture a = load_cnn_train_config(config).cnn.architecture;
  ASSERT_TRUE(a.linear_skip);
  const std::vector<CnnDims> dims = train_and_evaluate_cnn_blobs(config, dir + "/run");
  ASSERT_EQ(dims.size(), 2u);
  for (const CnnDims& d : dims) {
    EXPECT_EQ(d.fc2_outputs, a.fc2_outputs + 2 * a.action_dim);
    EXPECT_EQ(d.image_features, kCnnFeaturesSoftArgmax);
  }
  const nlohmann::json s = nlohmann::json::parse(read_text(dir + "/run/summary.json"));
  EXPECT_EQ(s["architecture"]["linear_skip"], true);
  EXPECT_EQ(s["architecture"]["fc2"], a.fc2_outputs);  // the trained network's FC2, before the fold
}

// cnn.robot_input: joints (Table I, J = 2n) by default; state makes the network read all of x
// (J = dX = 2n + 6P), in both blobs, whose normalisation then spans the end-effector points;
// the run evaluates through the runtime.
TEST(CnnTrainConfig, RobotInputStateKeyAndARun) {
  const std::string dir = unique_temp("gpsplace_cnn_robot_input");
  std::filesystem::remove_all(dir);
  auto with_cnn_key = [&](const std::string& line) { return tiny_config_with_cnn_key(dir, "r.yaml", line); };
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).cnn.robot_input, CnnRobotInput::kJoints);
  expect_config_error_naming(with_cnn_key("  robot_input: pose"), "cnn.robot_input");
  const std::string config = with_cnn_key("  image_features: soft_argmax\n  robot_input: state");
  ASSERT_EQ(load_cnn_train_config(config).cnn.robot_input, CnnRobotInput::kState);
  const std::vector<CnnDims> dims = train_and_evaluate_cnn_blobs(config, dir + "/run");
  ASSERT_EQ(dims.size(), 2u);
  ValidatedBlob blob;
  std::string message;
  ASSERT_TRUE(read_blob_file(dir + "/run/policy.blob", &blob, &message)) << message;
  const uint32_t n = blob.view.layout.joints, dX = blob.view.layout.state_dim;
  ASSERT_GT(dX, 2 * n);
  for (const CnnDims& d : dims) EXPECT_EQ(d.joint_dim, dX);
  const ObservationNormalisationView& norm = blob.view.cnn.normalisation;
  ASSERT_EQ(norm.joint_dim, dX);
  // The end-effector points (m, base frame) of a UR10 reaching over its table: fitted, not the
  // identity normalisation, and within the arm's 1.3 m reach.
  for (uint32_t k = 2 * n; k < 2 * n + 3 * blob.view.layout.points; ++k) {
    EXPECT_LT(std::abs(norm.joint_mean[k]), 1.5f) << k;
    EXPECT_NE(norm.joint_std[k], 1.0f) << k;
  }
  const nlohmann::json s = nlohmann::json::parse(read_text(dir + "/run/summary.json"));
  EXPECT_EQ(s["architecture"]["robot_input"], "state");
}

// cnn.phase_input: the network reads [q; qd] and the step's phase t / (T - 1) (J = 2n + 1); the
// phase's normalisation is fitted over the horizon's steps (mean 1/2, the std of T evenly spaced
// values in [0, 1]); eval runs the float and int8 blobs. The same run takes head steps and a
// joint coverage below 1: the summary then reports the min/max calibration's action error beside
// the shipped model's, on the same observations.
TEST(CnnTrainConfig, PhaseInputKeyAndARun) {
  const std::string dir = unique_temp("gpsplace_cnn_phase");
  std::filesystem::remove_all(dir);
  EXPECT_FALSE(load_cnn_train_config(tiny_config(dir, 16)).cnn.phase_input);
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "bad.yaml", "  phase_input: 2"), "cnn.phase_input");
  const std::string config = tiny_config_with_cnn_key(
      dir, "p.yaml", "  phase_input: true\n  head_train_steps: 40\n  calibration_joint_coverage: 0.99");
  ASSERT_TRUE(load_cnn_train_config(config).cnn.phase_input);
  EXPECT_EQ(load_cnn_train_config(config).cnn.calibration_joint_coverage, 0.99);
  const std::vector<CnnDims> dims = train_and_evaluate_cnn_blobs(config, dir + "/run");
  ASSERT_EQ(dims.size(), 2u);
  ValidatedBlob blob;
  std::string message;
  ASSERT_TRUE(read_blob_file(dir + "/run/policy.blob", &blob, &message)) << message;
  const uint32_t n = blob.view.layout.joints, T = blob.view.tvlg.horizon;
  for (const CnnDims& d : dims) EXPECT_EQ(d.joint_dim, 2 * n + 1);
  const ObservationNormalisationView& norm = blob.view.cnn.normalisation;
  ASSERT_EQ(norm.phase_input, 1u);
  EXPECT_NEAR(norm.joint_mean[2 * n], 0.5f, 1e-5);
  const double spread = std::sqrt((T + 1.0) / (12.0 * (T - 1.0)));  // population std of t / (T - 1)
  EXPECT_NEAR(norm.joint_std[2 * n], spread, 1e-4);
  const nlohmann::json s = nlohmann::json::parse(read_text(dir + "/run/summary.json"));
  EXPECT_EQ(s["architecture"]["phase_input"], true);
  ASSERT_TRUE(s["int8_action_error_minmax"].is_object());
  EXPECT_EQ(s["int8_action_error_minmax"]["samples"], s["int8_action_error"]["samples"]);
  EXPECT_EQ(s["int8_action_error_minmax"]["float_rms_rad"], s["int8_action_error"]["float_rms_rad"]);
  EXPECT_GT(s["int8_action_error_minmax"]["rms_rad"].get<double>(), 0.0);
}

// cnn.calibration_joint_coverage: absent = 1 (min/max); in [0.5, 1], refused naming the key.
// cnn.calibration_fc2_scales: per_tensor (absent) or per_channel.
TEST(CnnTrainConfig, CalibrationJointCoverageKey) {
  const std::string dir = unique_temp("gpsplace_cnn_coverage");
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).cnn.calibration_joint_coverage, 1.0);
  EXPECT_FALSE(load_cnn_train_config(tiny_config(dir, 16)).cnn.calibration_fc2_channel_scales);
  EXPECT_TRUE(load_cnn_train_config(tiny_config_with_cnn_key(dir, "s.yaml", "  calibration_fc2_scales: per_channel"))
                  .cnn.calibration_fc2_channel_scales);
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "b.yaml", "  calibration_fc2_scales: per_row"),
                             "cnn.calibration_fc2_scales");
  for (const char* bad : {"  calibration_joint_coverage: 1.2", "  calibration_joint_coverage: 0.1"}) {
    expect_config_error_naming(tiny_config_with_cnn_key(dir, "c.yaml", bad), "cnn.calibration_joint_coverage");
  }
}

// cnn.int8_head_bits: 8 (absent) or 16, and not 16 with calibration_fc2_scales: per_channel. A
// run with 16 writes an int8 blob with the 16-bit head that eval runs, and the summary compares
// its action error with the 8-bit head's on the same observations.
TEST(CnnTrainConfig, Int8HeadBitsKeyAndARun) {
  const std::string dir = unique_temp("gpsplace_cnn_head16");
  std::filesystem::remove_all(dir);
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).cnn.int8_head_bits, 8);
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "b.yaml", "  int8_head_bits: 12"), "cnn.int8_head_bits");
  expect_config_error_naming(
      tiny_config_with_cnn_key(dir, "c.yaml", "  int8_head_bits: 16\n  calibration_fc2_scales: per_channel"),
      "cnn.int8_head_bits");
  const std::string config = tiny_config_with_cnn_key(dir, "h.yaml", "  int8_head_bits: 16");
  ASSERT_EQ(load_cnn_train_config(config).cnn.int8_head_bits, 16);
  ASSERT_EQ(train_and_evaluate_cnn_blobs(config, dir + "/run").size(), 2u);
  ValidatedBlob blob;
  std::string message;
  ASSERT_TRUE(read_blob_file(dir + "/run/policy_int8.blob", &blob, &message)) << message;
  EXPECT_EQ(blob.view.cnn.format, CnnNumericFormat::kInt8Head16);
  EXPECT_STREQ(cnn_format_name(blob.view), "int8");  // eval's --quant int8 takes either int8 format
  const nlohmann::json s = nlohmann::json::parse(read_text(dir + "/run/summary.json"));
  EXPECT_EQ(s["int8_head_bits"], 16);
  ASSERT_TRUE(s["int8_action_error_minmax"].is_object());
  EXPECT_EQ(s["int8_action_error_minmax"]["samples"], s["int8_action_error"]["samples"]);
  EXPECT_LT(s["int8_action_error"]["concat_rms"].get<double>(), s["int8_action_error_minmax"]["concat_rms"].get<double>());
}

// cnn.int8_tuning {steps, learning_rate, batch_size, check_every}: off by default, unknown keys
// and per-channel FC2 scales refused. A run with it writes the same float blob as without (the
// tuned network goes to the int8 blob only), an int8 blob that eval runs, and the tuning's
// report, never worse than where it started, in the summary.
TEST(CnnTrainConfig, Int8TuningKeysAndARun) {
  const std::string dir = unique_temp("gpsplace_cnn_int8_tuning");
  std::filesystem::remove_all(dir);
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).cnn.int8_tuning_steps, 0);
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "b.yaml", "  int8_tuning: {step: 3}"),
                             "cnn.int8_tuning");
  expect_config_error_naming(tiny_config_with_cnn_key(dir, "c.yaml", "  int8_tuning: {steps: -1}"),
                             "cnn.int8_tuning.steps");
  expect_config_error_naming(
      tiny_config_with_cnn_key(dir, "d.yaml", "  int8_tuning: {steps: 5}\n  calibration_fc2_scales: per_channel"),
      "cnn.int8_tuning");
  const std::string plain = tiny_config_with_cnn_key(dir, "p.yaml", "  int8_head_bits: 16");
  const std::string tuned = tiny_config_with_cnn_key(
      dir, "t.yaml", "  int8_head_bits: 16\n  int8_tuning: {steps: 20, learning_rate: 1.0e-5, batch_size: 16, check_every: 5}");
  const CnnTrainConfig c = load_cnn_train_config(tuned);
  EXPECT_EQ(c.cnn.int8_tuning_steps, 20);
  EXPECT_EQ(c.cnn.int8_tuning_batch_size, 16);
  EXPECT_EQ(c.cnn.int8_tuning_check_every, 5);
  EXPECT_DOUBLE_EQ(c.cnn.int8_tuning_learning_rate, 1e-5);
  ASSERT_EQ(train_and_evaluate_cnn_blobs(plain, dir + "/plain").size(), 2u);
  ASSERT_EQ(train_and_evaluate_cnn_blobs(tuned, dir + "/tuned").size(), 2u);
  EXPECT_EQ(read_text(dir + "/plain/policy.blob"), read_text(dir + "/tuned/policy.blob"));
  const nlohmann::json s = nlohmann::json::parse(read_text(dir + "/tuned/summary.json"));
  ASSERT_TRUE(s["int8_tuning"].is_object()) << s.dump();
  // the int8 blob changes unless the untuned weights were the best checked
  EXPECT_EQ(read_text(dir + "/plain/policy_int8.blob") == read_text(dir + "/tuned/policy_int8.blob"),
            s["int8_tuning"]["best_step"] == 0);
  EXPECT_EQ(s["int8_tuning"]["steps_taken"], 20);
  EXPECT_EQ(s["int8_tuning"]["best_step"].get<int>() % 5, 0);
  EXPECT_LE(s["int8_tuning"]["final_rms_gap_rad"].get<double>(), s["int8_tuning"]["initial_rms_gap_rad"].get<double>());
  EXPECT_TRUE(nlohmann::json::parse(read_text(dir + "/plain/summary.json"))["int8_tuning"].is_null());
  EXPECT_EQ(s["int8_tuning"]["selection"], "smallest_gap");
  EXPECT_TRUE(s["int8_tuning"]["candidates"].empty());
}

// cnn.robot_input: target_relative needs the pose term (it trains the network's estimate of
// the target) and refuses the object's offset labels and a joint re-normalisation;
// image_to_fc2: false only with it. A run exports plain networks of J = dX inputs (the estimate
// folded into FC2, target_estimate_fold.hpp) that eval runs, float and int8.
TEST(CnnTrainConfig, RobotInputTargetRelativeKeysAndARun) {
  const std::string dir = unique_temp("gpsplace_cnn_target_relative");
  std::filesystem::remove_all(dir);
  auto with_cnn_key = [&](const std::string& line) { return tiny_config_with_cnn_key(dir, "t.yaml", line); };
  const std::string pose = "  pose_regression: {images_per_iteration: 30, weight: 50.0, pool: 50, holdout: 20}";
  EXPECT_TRUE(load_cnn_train_config(tiny_config(dir, 16)).cnn.architecture.image_to_fc2);
  expect_config_error_naming(with_cnn_key("  robot_input: target_relative"), "cnn.robot_input");
  expect_config_error_naming(
      with_cnn_key("  robot_input: target_relative\n  pose_regression: {images_per_iteration: 30, object_offset: true}"),
      "pose_regression.object_offset");
  expect_config_error_naming(
      with_cnn_key("  robot_input: target_relative\n  refit_joint_normalisation: true\n" + pose),
      "cnn.refit_joint_normalisation");
  expect_config_error_naming(with_cnn_key("  image_to_fc2: false"), "cnn.image_to_fc2");
  expect_config_error_naming(with_cnn_key("  robot_input: target_relative\n  image_to_fc2: 3\n" + pose),
                             "cnn.image_to_fc2");
  const std::string config = with_cnn_key("  image_features: soft_argmax\n  fc1_outputs: 0\n"
                                          "  robot_input: target_relative\n  image_to_fc2: false\n" + pose);
  const CnnTrainConfig loaded = load_cnn_train_config(config);
  ASSERT_EQ(loaded.cnn.robot_input, CnnRobotInput::kTargetRelative);
  EXPECT_FALSE(loaded.cnn.architecture.image_to_fc2);
  const std::vector<CnnDims> dims = train_and_evaluate_cnn_blobs(config, dir + "/run");
  ASSERT_EQ(dims.size(), 2u);
  ValidatedBlob blob;
  std::string message;
  ASSERT_TRUE(read_blob_file(dir + "/run/policy.blob", &blob, &message)) << message;
  for (const CnnDims& d : dims) {
    EXPECT_EQ(d.joint_dim, blob.view.layout.state_dim);
    EXPECT_EQ(d.fc2_outputs, loaded.cnn.architecture.fc2_outputs);
    EXPECT_EQ(d.image_features, kCnnFeaturesSoftArgmax);
  }
  const nlohmann::json s = nlohmann::json::parse(read_text(dir + "/run/summary.json"));
  EXPECT_EQ(s["architecture"]["robot_input"], "target_relative");
  EXPECT_EQ(s["architecture"]["image_to_fc2"], false);
}

// cnn.unread_robot_inputs: none by default, another word names the key; with joint_angles a run
// exports networks that eval runs (their q columns zero: UnreadRobotInputs.* in tests/cnn).
TEST(CnnTrainConfig, UnreadRobotInputsKeysAndARun) {
  const std::string dir = unique_temp("gpsplace_cnn_unread");
  std::filesystem::remove_all(dir);
  auto with_cnn_key = [&](const std::string& line) { return tiny_config_with_cnn_key(dir, "u.yaml", line); };
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).cnn.unread_robot_inputs, UnreadRobotInputs::kNone);
  expect_config_error_naming(with_cnn_key("  unread_robot_inputs: elbow"), "cnn.unread_robot_inputs");
  EXPECT_EQ(load_cnn_train_config(with_cnn_key("  unread_robot_inputs: joints")).cnn.unread_robot_inputs,
            UnreadRobotInputs::kJoints);
  // The tiny config reads [q; qd] alone: without points, the points' velocities are no choice.
  expect_config_error_naming(with_cnn_key("  unread_robot_inputs: joints_and_point_velocities"),
                             "cnn.unread_robot_inputs");
  const std::string config = with_cnn_key("  unread_robot_inputs: joint_angles");
  ASSERT_EQ(load_cnn_train_config(config).cnn.unread_robot_inputs, UnreadRobotInputs::kJointAngles);
  EXPECT_EQ(train_and_evaluate_cnn_blobs(config, dir + "/run").size(), 2u);
  const nlohmann::json s = nlohmann::json::parse(read_text(dir + "/run/summary.json"));
  EXPECT_EQ(s["architecture"]["unread_robot_inputs"], "joint_angles");
}

// Which of x = [q; qd; points; point velocities] each mode leaves unread (n = 2 joints, P = 1).
TEST(CnnTrainConfig, UnreadRobotInputMask) {
  using U = UnreadRobotInputs;
  const std::vector<bool> none(10, false);
  EXPECT_EQ(unread_robot_input_mask(U::kNone, 2, 10), none);
  EXPECT_EQ(unread_robot_input_mask(U::kJointAngles, 2, 10),
            (std::vector<bool>{true, true, false, false, false, false, false, false, false, false}));
  EXPECT_EQ(unread_robot_input_mask(U::kJoints, 2, 10),
            (std::vector<bool>{true, true, true, true, false, false, false, false, false, false}));
  EXPECT_EQ(unread_robot_input_mask(U::kJointsAndPointVelocities, 2, 10),
            (std::vector<bool>{true, true, true, true, false, false, false, true, true, true}));
  EXPECT_EQ(unread_robot_input_mask(U::kJoints, 2, 4), (std::vector<bool>(4, true)));
  EXPECT_TRUE(unread_robot_input_mask(U::kJointsAndPointVelocities, 2, 4).empty());  // no points
  EXPECT_TRUE(unread_robot_input_mask(U::kJointsAndPointVelocities, 2, 13).empty());  // not 6P
  EXPECT_TRUE(unread_robot_input_mask(U::kJoints, 2, 3).empty());                      // J < 2n
}

// cnn.pose_regression: off by default, range errors name the key; on, every policy step trains
// the target-position term on a pool of rendered images that grows to its cap, and the run
// reports the head's error on the pool and on held-out images.
TEST(CnnTrainConfig, PoseRegressionKeysAndARun) {
  const std::string dir = unique_temp("gpsplace_cnn_pose");
  std::filesystem::remove_all(dir);
  auto with_cnn_key = [&](const std::string& line) { return tiny_config_with_cnn_key(dir, "p.yaml", line); };
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).cnn.pose_regression.images_per_iteration, 0);
  for (const char* bad : {"  pose_regression: {weight: -1}", "  pose_regression: {images_per_iteration: -2}",
                          "  pose_regression: {margin: 2}", "  pose_regression: {pool: 0}",
                          "  pose_regression: {images: 10}"}) {
    try {
      load_cnn_train_config(with_cnn_key(bad));
      FAIL() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("pose_regression"), std::string::npos) << e.what();
    }
  }
  CnnTrainConfig config = load_cnn_train_config(with_cnn_key(
      "  image_features: soft_argmax\n  fc1_outputs: 0\n"
      "  pose_regression: {images_per_iteration: 30, weight: 50.0, margin: 0.01, pool: 50, holdout: 20}"));
  const PoseRegressionSettings& pr = config.cnn.pose_regression;
  EXPECT_EQ(pr.images_per_iteration, 30);
  EXPECT_EQ(pr.weight, 50.0);
  EXPECT_EQ(pr.margin, 0.01);
  EXPECT_EQ(pr.pool, 50);
  EXPECT_EQ(pr.holdout, 20);
  const CnnTrainResult result = train_cnn_badmm(config, {});
  ASSERT_TRUE(result.error.empty()) << result.error;
  ASSERT_EQ(result.history.size(), 2u);
  EXPECT_EQ(result.history[0].pose_pool_size, 30);
  EXPECT_EQ(result.history[1].pose_pool_size, 50);  // 60 rendered, the newest 50 kept
  auto norm = [](const std::array<double, 3>& d) { return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]); };
  for (const CnnIterationStats& s : result.history) {
    // Errors in cm of target position: finite, and below the 10 cm half side of the square
    // times 2 (a head that learnt nothing would still be within the box's range of labels).
    EXPECT_GT(s.pose_pool_cm, 0.0);
    EXPECT_LT(s.pose_pool_cm, 20.0);
    EXPECT_GT(s.pose_holdout_cm, 0.0);
    EXPECT_LT(s.pose_holdout_cm, 20.0);
    // The sampling network's estimate on its runs' last images: measured at every condition.
    for (const CnnConditionIterationStats& c : s.conditions) {
      EXPECT_GT(c.controller_last_estimate_cm, 0.0);
      EXPECT_LT(c.controller_last_estimate_cm, 100.0);
      EXPECT_GT(c.cnn_last_estimate_cm, 0.0);
      EXPECT_LT(c.cnn_last_estimate_cm, 100.0);
      // And on every step's image, T = 20, beside the object's offset in that state. Both
      // noiseless runs start from the same x_0: the same first image, the same estimate, the same
      // offset; the last step's is the log's last-image column.
      const int T = config.base.plant.horizon;
      ASSERT_EQ(c.controller_estimate_cm.size(), static_cast<size_t>(T));
      ASSERT_EQ(c.cnn_estimate_cm.size(), static_cast<size_t>(T));
      ASSERT_EQ(c.controller_offset_cm.size(), static_cast<size_t>(T));
      ASSERT_EQ(c.cnn_offset_cm.size(), static_cast<size_t>(T));
      EXPECT_EQ(c.controller_estimate_cm.back(), c.controller_last_estimate_cm);
      EXPECT_EQ(c.cnn_estimate_cm.back(), c.cnn_last_estimate_cm);
      EXPECT_EQ(c.controller_estimate_cm.front(), c.cnn_estimate_cm.front());
      EXPECT_EQ(c.controller_offset_cm.front(), c.cnn_offset_cm.front());
      // The peg starts above and beside the hole: centimetres away, not at the target.
      EXPECT_GT(norm(c.cnn_offset_cm.front()), 1.0);
    }
  }
  // After one trajectory step the noiseless controllers bring the peg closer to the hole (the
  // first round's have zero mean and hold the arm).
  for (const CnnConditionIterationStats& c : result.history[1].conditions) {
    EXPECT_LT(norm(c.controller_offset_cm.back()), norm(c.controller_offset_cm.front()) - 1.0);
  }
  // The second round samples the network the first trained: its estimate is better than the
  // untrained one's on the controllers' last images.
  auto mean_controller_estimate = [](const CnnIterationStats& s) {
    double sum = 0.0;
    for (const CnnConditionIterationStats& c : s.conditions) sum += c.controller_last_estimate_cm;
    return sum / static_cast<double>(s.conditions.size());
  };
  EXPECT_LT(mean_controller_estimate(result.history[1]), mean_controller_estimate(result.history[0]));
  ASSERT_FALSE(result.blob.empty());
  // With the object's offset in the labels (a non-boolean names the key) the run trains too.
  expect_config_error_naming(with_cnn_key("  pose_regression: {object_offset: 2}"),
                             "pose_regression.object_offset");
  expect_config_error_naming(with_cnn_key("  pose_regression: {arm_follows_target: 1.5}"),
                             "pose_regression.arm_follows_target");
  EXPECT_EQ(pr.arm_follows_target, 0.0);
  EXPECT_EQ(load_cnn_train_config(with_cnn_key("  pose_regression: {images_per_iteration: 30, arm_follows_target: 0.5}"))
                .cnn.pose_regression.arm_follows_target,
            0.5);
  EXPECT_FALSE(pr.object_offset);
  config.cnn.pose_regression.object_offset = true;
  config.base.iterations = 1;
  const CnnTrainResult with_offset = train_cnn_badmm(config, {});
  ASSERT_TRUE(with_offset.error.empty()) << with_offset.error;
  ASSERT_EQ(with_offset.history.size(), 1u);
  EXPECT_EQ(with_offset.history[0].pose_pool_size, 30);
  EXPECT_GT(with_offset.history[0].pose_holdout_cm, 0.0);
  EXPECT_TRUE(std::isfinite(with_offset.history[0].pose_holdout_cm));
}

TEST(CnnTrainConfig, LabelRunsKey) {
  const std::string dir = unique_temp("gpsplace_cnn_label_key");
  const std::string text = read_text(tiny_config(dir, 16));
  auto with_sampling_key = [&](const std::string& line) {
    const std::string path = dir + "/l.yaml";
    std::ofstream(path) << text << line << "\n";  // appended to the last section, sampling
    return path;
  };
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).sampling.label_runs, 0);  // off unless asked for
  EXPECT_EQ(load_cnn_train_config(with_sampling_key("  label_runs: 3")).sampling.label_runs, 3);
  for (const char* bad : {"  label_runs: -1", "  label_runs: 1000", "  label_runs: two"}) {
    try {
      load_cnn_train_config(with_sampling_key(bad));
      FAIL() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("sampling.label_runs"), std::string::npos) << e.what();
    }
  }
}

// cnn.final_learning_rate: absent = a constant step size; at most learning_rate; it reaches the
// policy trainer's schedule (PolicyTrainer.StepSizeFollowsAHalfCosineToTheFinalRate).
TEST(CnnTrainConfig, FinalLearningRateKey) {
  EXPECT_LT(load_cnn_train_config(tiny_config(unique_temp("gpsplace_cnn_lr"), 16)).cnn.final_learning_rate, 0.0);
  EXPECT_EQ(load_cnn_train_config(tiny_config_with_cnn_key(unique_temp("gpsplace_cnn_lr"), "c.yaml",
                                                           "  final_learning_rate: 1.0e-4"))
                .cnn.final_learning_rate,
            1e-4);
  for (const char* bad : {"  final_learning_rate: 1.0", "  final_learning_rate: -1.0e-4"}) {
    expect_config_error_naming(tiny_config_with_cnn_key(unique_temp("gpsplace_cnn_lr"), "c.yaml", bad),
                               "cnn.final_learning_rate");
  }
}

// cnn.head_train_steps / head_batch_size: absent = 0 (off, the paper; the batch size then the
// joint steps'); non-negative integers, refused naming the key otherwise.
TEST(CnnTrainConfig, HeadTrainStepsKeys) {
  const CnnTrainConfig plain = load_cnn_train_config(tiny_config(unique_temp("gpsplace_cnn_head"), 16));
  EXPECT_EQ(plain.cnn.head_train_steps, 0);
  EXPECT_EQ(plain.cnn.head_batch_size, 0);
  const CnnTrainConfig head = load_cnn_train_config(tiny_config_with_cnn_key(
      unique_temp("gpsplace_cnn_head"), "c.yaml", "  head_train_steps: 20000\n  head_batch_size: 100"));
  EXPECT_EQ(head.cnn.head_train_steps, 20000);
  EXPECT_EQ(head.cnn.head_batch_size, 100);
  for (const char* bad : {"  head_train_steps: -1", "  head_train_steps: 1.5"}) {
    expect_config_error_naming(tiny_config_with_cnn_key(unique_temp("gpsplace_cnn_head"), "c.yaml", bad),
                               "cnn.head_train_steps");
  }
  expect_config_error_naming(
      tiny_config_with_cnn_key(unique_temp("gpsplace_cnn_head"), "c.yaml", "  head_batch_size: -3"),
      "cnn.head_batch_size");
}

TEST(CnnTrainConfig, ReplayAndPrecisionWeightingKeys) {
  const std::string dir = unique_temp("gpsplace_cnn_keys");
  const std::string text = read_text(tiny_config(dir, 16));
  auto with_cnn_key = [&](const std::string& line) {
    std::string t = text;
    const size_t at = t.find("  calibration_samples:");
    t.insert(at, line + "\n");
    const std::string path = dir + "/k.yaml";
    std::ofstream(path) << t;
    return path;
  };
  const CnnTrainConfig ok =
      load_cnn_train_config(with_cnn_key("  replay_iterations: 3\n  precision_weighting: task_curvature"));
  EXPECT_EQ(ok.cnn.replay_iterations, 3);
  EXPECT_EQ(ok.cnn.precision_weighting, PrecisionWeighting::kTaskCurvature);
  EXPECT_EQ(load_cnn_train_config(with_cnn_key("  precision_weighting: unit_trace")).cnn.precision_weighting,
            PrecisionWeighting::kUnitTrace);
  EXPECT_EQ(load_cnn_train_config(with_cnn_key("  precision_weighting: isotropic")).cnn.precision_weighting,
            PrecisionWeighting::kIsotropic);
  EXPECT_EQ(ok.cnn.perturbed_states.per_step, 0);  // off unless asked for
  const CnnTrainConfig perturbed = load_cnn_train_config(
      with_cnn_key("  perturbed_states: {per_step: 3, joint_sigma: 0.02, velocity_sigma: 0.1}"));
  EXPECT_EQ(perturbed.cnn.perturbed_states.per_step, 3);
  EXPECT_EQ(perturbed.cnn.perturbed_states.joint_sigma, 0.02);
  EXPECT_EQ(perturbed.cnn.perturbed_states.velocity_sigma, 0.1);
  for (const char* bad : {"  perturbed_states: {per_step: -1}", "  perturbed_states: {joint_sigma: -0.1}",
                          "  perturbed_states: {copies: 2}"}) {
    try {
      load_cnn_train_config(with_cnn_key(bad));
      FAIL() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("cnn.perturbed_states."), std::string::npos) << e.what();
    }
  }
  for (const char* bad : {"  replay_iterations: 0", "  precision_weighting: median"}) {
    try {
      load_cnn_train_config(with_cnn_key(bad));
      FAIL() << "accepted " << bad;
    } catch (const ConfigError& e) {
      const std::string key = std::string(bad).substr(2, std::string(bad).find(':') - 2);
      EXPECT_NE(std::string(e.what()).find("cnn." + key), std::string::npos) << e.what();
    }
  }
}

TEST(CnnTrainConfig, ShippedCnnConfigsLoad) {
  for (const char* name : {"peg_cnn", "peg_cnn_fast", "peg_cnn_iva3", "peg_cnn_nofc1", "peg_cnn_fast_onpolicy",
                           "peg_cnn_fast_perturbed", "peg_cnn_fast_enlarged", "peg_cnn_fast_softargmax",
                           "peg_cnn_fast_target_relative", "peg_cnn_fast_target_relative_features",
                           "peg_cnn_fast_mirror", "peg_cnn_fast_approach_phase_label_runs",
                           "peg_cnn_fast_shifted", "peg_cnn_fast_shifted_selected",
                           "peg_cnn_fast_shifted_selected_tuned", "peg_cnn_fast_shifted_targets_decayed"}) {
    const std::string path = std::string(GPSPLACE_SOURCE_DIR "/host/configs/") + name + ".yaml";
    ASSERT_NO_THROW(load_cnn_train_config(path)) << path;
  }
  const CnnTrainConfig fast = load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast.yaml");
  const CnnTrainConfig onpolicy = load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_onpolicy.yaml");
  EXPECT_EQ(fast.sampling.epsilon, 0.95);
  EXPECT_EQ(fast.cnn.precision_weighting, PrecisionWeighting::kController);
  EXPECT_EQ(onpolicy.sampling.epsilon, 0.2);
  EXPECT_EQ(onpolicy.cnn.precision_weighting, PrecisionWeighting::kIsotropic);
  EXPECT_EQ(onpolicy.cnn.train_steps, 1000);
  EXPECT_EQ(onpolicy.cnn.architecture.image_width, fast.cnn.architecture.image_width);
  EXPECT_EQ(onpolicy.base.iterations, fast.base.iterations);
  const CnnTrainConfig perturbed = load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_perturbed.yaml");
  EXPECT_EQ(perturbed.sampling.epsilon, 0.95);  // the paper's sampling
  EXPECT_EQ(perturbed.cnn.perturbed_states.per_step, 4);
  EXPECT_EQ(perturbed.cnn.precision_weighting, PrecisionWeighting::kIsotropic);
  EXPECT_EQ(fast.cnn.perturbed_states.per_step, 0);
  // peg_cnn_fast_perturbed.yaml with the peg, hole and block enlarged and anti-aliased pixels.
  const CnnTrainConfig enlarged = load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_enlarged.yaml");
  EXPECT_EQ(enlarged.base.task.peg.radius, 0.03);
  EXPECT_EQ(enlarged.base.task.peg.clearance, 0.0045);
  EXPECT_EQ(enlarged.base.task.peg.block_size, 0.24);
  EXPECT_EQ(enlarged.base.plant.camera.supersampling, 4);
  EXPECT_EQ(perturbed.base.task.peg.radius, 0.02);
  EXPECT_EQ(perturbed.base.plant.camera.supersampling, 1);
  EXPECT_EQ(enlarged.sampling.epsilon, perturbed.sampling.epsilon);
  EXPECT_EQ(enlarged.cnn.train_steps, perturbed.cnn.train_steps);
  EXPECT_EQ(enlarged.cnn.weight_decay, perturbed.cnn.weight_decay);
  EXPECT_EQ(enlarged.cnn.perturbed_states.per_step, perturbed.cnn.perturbed_states.per_step);
  EXPECT_EQ(enlarged.cnn.precision_weighting, perturbed.cnn.precision_weighting);
  // peg_cnn_fast_enlarged.yaml with soft-argmax feature points straight into FC2.
  const CnnTrainConfig soft = load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_softargmax.yaml");
  EXPECT_TRUE(soft.cnn.architecture.soft_argmax);
  EXPECT_EQ(soft.cnn.architecture.fc1_outputs, 0u);
  EXPECT_EQ(soft.cnn.softmax_gain, 1.0);
  EXPECT_FALSE(enlarged.cnn.architecture.soft_argmax);
  EXPECT_EQ(soft.base.task.peg.radius, enlarged.base.task.peg.radius);
  EXPECT_EQ(soft.base.plant.camera.supersampling, enlarged.base.plant.camera.supersampling);
  EXPECT_EQ(soft.cnn.train_steps, enlarged.cnn.train_steps);
  EXPECT_EQ(soft.cnn.weight_decay, enlarged.cnn.weight_decay);
  EXPECT_EQ(soft.cnn.perturbed_states.per_step, enlarged.cnn.perturbed_states.per_step);
  EXPECT_EQ(soft.base.iterations, enlarged.base.iterations);
  // peg_cnn_fast_softargmax.yaml with the target estimate and the pose term that trains it.
  const CnnTrainConfig relative =
      load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_target_relative.yaml");
  EXPECT_EQ(relative.cnn.robot_input, CnnRobotInput::kTargetRelative);
  EXPECT_FALSE(relative.cnn.architecture.image_to_fc2);
  EXPECT_EQ(relative.cnn.pose_regression.images_per_iteration, 400);
  EXPECT_EQ(relative.cnn.pose_regression.weight, 1000.0);
  EXPECT_EQ(soft.cnn.robot_input, CnnRobotInput::kJoints);
  EXPECT_EQ(relative.cnn.architecture.soft_argmax, soft.cnn.architecture.soft_argmax);
  EXPECT_EQ(relative.cnn.train_steps, soft.cnn.train_steps);
  EXPECT_EQ(relative.cnn.weight_decay, soft.cnn.weight_decay);
  EXPECT_EQ(relative.base.iterations, soft.base.iterations);
  // The target-relative config with the feature points into FC2 as well; nothing else differs.
  const CnnTrainConfig features =
      load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_target_relative_features.yaml");
  EXPECT_TRUE(features.cnn.architecture.image_to_fc2);
  EXPECT_EQ(features.cnn.robot_input, CnnRobotInput::kTargetRelative);
  EXPECT_EQ(features.badmm.trust_region, TrustRegion::kController);
  EXPECT_EQ(features.cnn.train_steps, relative.cnn.train_steps);
  EXPECT_EQ(features.cnn.pose_regression.weight, relative.cnn.pose_regression.weight);
  EXPECT_EQ(features.cnn.perturbed_states.per_step, relative.cnn.perturbed_states.per_step);
  EXPECT_EQ(features.badmm.dual.max_weight, relative.badmm.dual.max_weight);
  EXPECT_EQ(features.base.iterations, relative.base.iterations);
  // The same with mirror descent.
  const CnnTrainConfig mirror = load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_mirror.yaml");
  EXPECT_EQ(mirror.badmm.trust_region, TrustRegion::kPolicy);
  EXPECT_EQ(mirror.badmm.linearisation_method, PolicyLinearisationMethod::kNetworkJacobian);
  EXPECT_EQ(mirror.badmm.policy_centre_max_gap_cm, 5.0);
  EXPECT_EQ(mirror.base.step.min_step_mult, 0.5);
  EXPECT_EQ(mirror.base.step.max_step_mult, 3.0);
  EXPECT_TRUE(mirror.cnn.architecture.image_to_fc2);
  EXPECT_EQ(mirror.cnn.robot_input, CnnRobotInput::kTargetRelative);
  EXPECT_EQ(mirror.cnn.pose_regression.images_per_iteration, relative.cnn.pose_regression.images_per_iteration);
  EXPECT_EQ(relative.badmm.trust_region, TrustRegion::kController);
  // The features config with the waypoint, q unread, the phase input and label runs; nothing else differs.
  const CnnTrainConfig approach =
      load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_approach_phase_label_runs.yaml");
  EXPECT_EQ(approach.base.cost.approach_height, 0.07);
  EXPECT_EQ(approach.base.cost.approach_steps, 10);
  EXPECT_EQ(approach.base.cost.approach_weight, 1.0);
  EXPECT_EQ(approach.cnn.unread_robot_inputs, UnreadRobotInputs::kJointAngles);
  EXPECT_TRUE(approach.cnn.phase_input);
  EXPECT_EQ(approach.sampling.label_runs, 4);
  EXPECT_EQ(features.base.cost.approach_steps, 0);
  EXPECT_EQ(features.cnn.unread_robot_inputs, UnreadRobotInputs::kNone);
  EXPECT_FALSE(features.cnn.phase_input);
  EXPECT_EQ(features.sampling.label_runs, 0);
  EXPECT_EQ(approach.cnn.robot_input, features.cnn.robot_input);
  EXPECT_EQ(approach.cnn.architecture.image_to_fc2, features.cnn.architecture.image_to_fc2);
  EXPECT_EQ(approach.cnn.train_steps, features.cnn.train_steps);
  EXPECT_EQ(approach.cnn.pose_regression.weight, features.cnn.pose_regression.weight);
  EXPECT_EQ(approach.cnn.perturbed_states.per_step, features.cnn.perturbed_states.per_step);
  EXPECT_EQ(approach.cnn.int8_head_bits, 8);
  EXPECT_EQ(approach.badmm.dual.max_weight, features.badmm.dual.max_weight);
  EXPECT_EQ(approach.sampling.epsilon, features.sampling.epsilon);
  EXPECT_EQ(approach.base.iterations, features.base.iterations);
  // The label-runs config with the shifted states and FC2 of 64 units; nothing else differs.
  const CnnTrainConfig shifted = load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_shifted.yaml");
  EXPECT_EQ(shifted.cnn.shifted_states.per_episode, 2);
  EXPECT_EQ(shifted.cnn.shifted_states.margin, 0.0);
  EXPECT_EQ(shifted.cnn.architecture.fc2_outputs, 64u);
  EXPECT_EQ(approach.cnn.shifted_states.per_episode, 0);
  EXPECT_EQ(approach.cnn.architecture.fc2_outputs, 20u);
  EXPECT_EQ(shifted.cnn.architecture.fc1_outputs, approach.cnn.architecture.fc1_outputs);
  EXPECT_EQ(shifted.cnn.architecture.soft_argmax, approach.cnn.architecture.soft_argmax);
  EXPECT_EQ(shifted.cnn.phase_input, approach.cnn.phase_input);
  EXPECT_EQ(shifted.cnn.unread_robot_inputs, approach.cnn.unread_robot_inputs);
  EXPECT_EQ(shifted.sampling.label_runs, approach.sampling.label_runs);
  EXPECT_EQ(shifted.base.cost.approach_steps, approach.base.cost.approach_steps);
  EXPECT_EQ(shifted.cnn.train_steps, approach.cnn.train_steps);
  EXPECT_EQ(shifted.cnn.perturbed_states.per_step, approach.cnn.perturbed_states.per_step);
  EXPECT_EQ(shifted.cnn.int8_head_bits, 8);
  EXPECT_EQ(shifted.sampling.epsilon, approach.sampling.epsilon);
  EXPECT_EQ(shifted.base.iterations, approach.base.iterations);
  // The shifted config with the best vertex runs' network deployed and the 16-bit int8 head; the
  // training is the same.
  const CnnTrainConfig selected =
      load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_shifted_selected.yaml");
  EXPECT_EQ(selected.cnn.network_selection, NetworkSelection::kBestTrainingRuns);
  EXPECT_EQ(selected.cnn.int8_head_bits, 16);
  EXPECT_EQ(shifted.cnn.network_selection, NetworkSelection::kLastIteration);
  EXPECT_EQ(selected.cnn.shifted_states.per_episode, shifted.cnn.shifted_states.per_episode);
  EXPECT_EQ(selected.cnn.shifted_states.margin, shifted.cnn.shifted_states.margin);
  EXPECT_EQ(selected.cnn.architecture.fc2_outputs, shifted.cnn.architecture.fc2_outputs);
  EXPECT_EQ(selected.cnn.phase_input, shifted.cnn.phase_input);
  EXPECT_EQ(selected.cnn.unread_robot_inputs, shifted.cnn.unread_robot_inputs);
  EXPECT_EQ(selected.cnn.train_steps, shifted.cnn.train_steps);
  EXPECT_EQ(selected.cnn.calibration_samples, shifted.cnn.calibration_samples);
  EXPECT_EQ(selected.sampling.label_runs, shifted.sampling.label_runs);
  EXPECT_EQ(selected.sampling.epsilon, shifted.sampling.epsilon);
  EXPECT_EQ(selected.base.cost.approach_steps, shifted.base.cost.approach_steps);
  EXPECT_EQ(selected.base.iterations, shifted.base.iterations);
  // The selected config with quantisation-aware tuning of the int8 network, the checked weights
  // chosen by their int8 vertex runs; the training is the same.
  const CnnTrainConfig tuned =
      load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_shifted_selected_tuned.yaml");
  EXPECT_EQ(tuned.cnn.int8_tuning_steps, 100);
  EXPECT_EQ(tuned.cnn.int8_tuning_check_every, 50);
  EXPECT_TRUE(tuned.cnn.int8_tuning_by_training_runs);
  EXPECT_EQ(selected.cnn.int8_tuning_steps, 0);
  EXPECT_EQ(tuned.cnn.network_selection, selected.cnn.network_selection);
  EXPECT_EQ(tuned.cnn.selection_targets, 0);
  EXPECT_FALSE(tuned.cnn.selection_vertices_first);
  EXPECT_EQ(tuned.cnn.int8_head_bits, selected.cnn.int8_head_bits);
  EXPECT_EQ(tuned.cnn.shifted_states.per_episode, selected.cnn.shifted_states.per_episode);
  EXPECT_EQ(tuned.cnn.architecture.fc2_outputs, selected.cnn.architecture.fc2_outputs);
  EXPECT_EQ(tuned.cnn.train_steps, selected.cnn.train_steps);
  EXPECT_EQ(tuned.sampling.label_runs, selected.sampling.label_runs);
  EXPECT_EQ(tuned.base.iterations, selected.base.iterations);
  // The tuned config with eight selection targets ranked after the vertices and Adam's step size
  // decayed over each policy step; nothing else differs.
  const CnnTrainConfig decayed =
      load_cnn_train_config(GPSPLACE_SOURCE_DIR "/host/configs/peg_cnn_fast_shifted_targets_decayed.yaml");
  EXPECT_EQ(decayed.cnn.selection_targets, 8);
  EXPECT_TRUE(decayed.cnn.selection_vertices_first);
  EXPECT_EQ(decayed.cnn.final_learning_rate, 1.0e-4);
  EXPECT_EQ(tuned.cnn.final_learning_rate, -1.0);  // a constant step
  EXPECT_EQ(decayed.cnn.learning_rate, tuned.cnn.learning_rate);
  EXPECT_EQ(decayed.cnn.network_selection, tuned.cnn.network_selection);
  EXPECT_EQ(decayed.cnn.int8_tuning_steps, tuned.cnn.int8_tuning_steps);
  EXPECT_EQ(decayed.cnn.int8_tuning_by_training_runs, tuned.cnn.int8_tuning_by_training_runs);
  EXPECT_EQ(decayed.cnn.int8_head_bits, tuned.cnn.int8_head_bits);
  EXPECT_EQ(decayed.cnn.shifted_states.per_episode, tuned.cnn.shifted_states.per_episode);
  EXPECT_EQ(decayed.cnn.architecture.fc2_outputs, tuned.cnn.architecture.fc2_outputs);
  EXPECT_EQ(decayed.cnn.train_steps, tuned.cnn.train_steps);
  EXPECT_EQ(decayed.sampling.label_runs, tuned.sampling.label_runs);
  EXPECT_EQ(decayed.sampling.epsilon, tuned.sampling.epsilon);
  EXPECT_EQ(decayed.base.iterations, tuned.base.iterations);
}

TEST(CnnTrainConfig, BadKeysNameTheFileAndKey) {
  const std::string dir = unique_temp("gpsplace_cnn_cfg");
  std::string text = read_text(tiny_config(dir, 16));
  const std::string path = dir + "/bad.yaml";
  std::ofstream(path) << text << "  bogus: 1\n";  // appended to the last section, sampling
  try {
    load_cnn_train_config(path);
    FAIL() << "accepted an unknown key";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sampling.bogus"), std::string::npos) << e.what();
  }
  const CommandResult r = run(std::string(GPSPLACE_CLI) + " train --config " + path + " --out " + dir + "/x");
  EXPECT_EQ(r.exit_code, 2);
  // An LG config must not carry CNN sections.
  const std::string lg = dir + "/lg.yaml";
  std::ofstream(lg) << "task: {name: peg}\ncnn: {train_steps: 3}\n";
  EXPECT_THROW(load_train_config(lg), ConfigError);
}

// The tiny config with `lines` at the start of its badmm section, written to dir/name.
std::string tiny_config_with_badmm_key(const std::string& dir, const std::string& name, const std::string& lines) {
  std::string t = read_text(tiny_config(dir, 16));
  const size_t at = t.find("\nbadmm:");
  EXPECT_NE(at, std::string::npos);
  t.insert(t.find('\n', at + 1) + 1, lines + "\n");
  const std::string path = dir + "/" + name;
  std::ofstream(path) << t;
  return path;
}

TEST(CnnTrainConfig, TrustRegionKey) {
  const std::string dir = unique_temp("gpsplace_cnn_trust");
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).badmm.trust_region, TrustRegion::kController);  // BADMM
  EXPECT_EQ(load_cnn_train_config(tiny_config_with_badmm_key(dir, "p.yaml", "  trust_region: policy")).badmm.trust_region,
            TrustRegion::kPolicy);
  expect_config_error_naming(tiny_config_with_badmm_key(dir, "b.yaml", "  trust_region: network"),
                             "badmm.trust_region");
  EXPECT_EQ(load_cnn_train_config(
                tiny_config_with_badmm_key(dir, "g.yaml", "  trust_region: policy\n  policy_centre_max_gap_cm: 5"))
                .badmm.policy_centre_max_gap_cm,
            5.0);
  EXPECT_TRUE(std::isinf(load_cnn_train_config(tiny_config(dir, 16)).badmm.policy_centre_max_gap_cm));
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).badmm.policy_centre_from_iteration, 1);
  EXPECT_EQ(load_cnn_train_config(
                tiny_config_with_badmm_key(dir, "f.yaml", "  trust_region: policy\n  policy_centre_from_iteration: 6"))
                .badmm.policy_centre_from_iteration,
            6);
  expect_config_error_naming(tiny_config_with_badmm_key(dir, "f0.yaml", "  policy_centre_from_iteration: 6"),
                             "badmm.policy_centre_from_iteration");  // BADMM has no π̂ centre
  expect_config_error_naming(
      tiny_config_with_badmm_key(dir, "f1.yaml", "  trust_region: policy\n  policy_centre_from_iteration: 0"),
      "badmm.policy_centre_from_iteration");
  expect_config_error_naming(tiny_config_with_badmm_key(dir, "h.yaml", "  policy_centre_max_gap_cm: 5"),
                             "badmm.policy_centre_max_gap_cm");  // BADMM has no π̂ centre
  expect_config_error_naming(
      tiny_config_with_badmm_key(dir, "n.yaml", "  trust_region: policy\n  policy_centre_max_gap_cm: -1"),
      "badmm.policy_centre_max_gap_cm");
  // π̂'s method, in the linearisation section.
  auto with_method = [&](const std::string& method) {
    std::string t = read_text(tiny_config(dir, 16));
    const std::string key = "  linearisation: {";
    const size_t at = t.find(key);
    EXPECT_NE(at, std::string::npos);
    t.insert(at + key.size(), "method: " + method + ", ");
    std::ofstream(dir + "/m.yaml") << t;
    return dir + "/m.yaml";
  };
  EXPECT_EQ(load_cnn_train_config(tiny_config(dir, 16)).badmm.linearisation_method,
            PolicyLinearisationMethod::kRegression);
  EXPECT_EQ(load_cnn_train_config(with_method("network_jacobian")).badmm.linearisation_method,
            PolicyLinearisationMethod::kNetworkJacobian);
  expect_config_error_naming(with_method("autograd"), "badmm.linearisation.method");
  // The tiny config's own inner_iterations line comes after, so this one is the duplicate the
  // parser sees first or last; either way a value of 2 must be refused with trust_region: policy.
  std::string t = read_text(tiny_config_with_badmm_key(dir, "q.yaml", "  trust_region: policy"));
  const size_t inner = t.find("  inner_iterations:");
  ASSERT_NE(inner, std::string::npos);
  t.replace(inner, t.find('\n', inner) - inner, "  inner_iterations: 2");
  std::ofstream(dir + "/i.yaml") << t;
  expect_config_error_naming(dir + "/i.yaml", "badmm.inner_iterations");
}

// With the network's linearisation as the trust region's centre (mirror-descent GPS) the
// trajectory step holds its KL bound to it and BADMM's dual step is off: the policy weights stay
// where they started, while the same run with the controller as the centre moves them.
TEST(CnnTraining, PolicyTrustRegionRunsWithoutTheBadmmDualStep) {
  CnnTrainConfig config = two_round_replay_config("gpsplace_cnn_mirror", 3);
  config.cnn.replay_iterations = 1;
  config.cnn.train_steps = 200;
  config.badmm.trust_region = TrustRegion::kPolicy;
  config.badmm.linearisation_method = PolicyLinearisationMethod::kNetworkJacobian;
  const CnnTrainResult mirror = train_cnn_badmm(config, {});
  ASSERT_TRUE(mirror.error.empty()) << mirror.error;
  ASSERT_EQ(mirror.history.size(), 3u);
  EXPECT_FALSE(mirror.blob.empty());
  const double initial = config.badmm.dual.initial_weight;
  const int horizon = 20;  // peg_cnn_fast.yaml's T; the trajectory step's bound is ε per step
  int centred_on_policy = 0;
  for (const CnnIterationStats& s : mirror.history) {
    for (const CnnConditionIterationStats& c : s.conditions) {
      if (s.iteration == 0) {
        EXPECT_FALSE(c.centred_on_policy);  // no policy step yet
      }
      centred_on_policy += c.centred_on_policy ? 1 : 0;
      if (c.step_held) {  // bounded around neither centre: the sampled controller was kept
        EXPECT_FALSE(c.centred_on_policy);
        EXPECT_EQ(c.kl, 0.0);
      }
      EXPECT_DOUBLE_EQ(c.mean_policy_weight, initial) << "iteration " << s.iteration;
      EXPECT_TRUE(std::isfinite(c.kl) && (c.kl > 0.0 || c.step_held));
      EXPECT_LE(c.kl, (1.0 + config.base.traj_opt.kl_tolerance) * config.base.traj_opt.base_kl_step * c.step_mult *
                          (horizon + 1))
          << "iteration " << s.iteration << " eta " << c.eta << " step_mult " << c.step_mult << " centred on the policy "
          << c.centred_on_policy;
      EXPECT_TRUE(std::isfinite(c.policy_kl));
    }
  }
  EXPECT_GT(centred_on_policy, 0);
  // With a gap of 0 cm a condition is centred on π̂ only where the noiseless CNN run ended no
  // farther from its target than the noiseless controller run.
  config.badmm.policy_centre_max_gap_cm = 0.0;
  const CnnTrainResult gated = train_cnn_badmm(config, {});
  ASSERT_TRUE(gated.error.empty()) << gated.error;
  int gated_on_policy = 0, gated_off = 0;
  for (const CnnIterationStats& s : gated.history) {
    for (const CnnConditionIterationStats& c : s.conditions) {
      if (s.iteration == 0) continue;
      if (c.centred_on_policy) {
        ++gated_on_policy;
        EXPECT_LE(c.cnn_distance_cm, c.controller_distance_cm) << "iteration " << s.iteration;
      } else {
        gated_off += c.cnn_distance_cm > c.controller_distance_cm ? 1 : 0;
      }
    }
  }
  EXPECT_GT(gated_off, 0);  // the tiny run's CNN is behind its controllers somewhere
  config.badmm.policy_centre_max_gap_cm = std::numeric_limits<double>::infinity();
  config.badmm.trust_region = TrustRegion::kController;
  const CnnTrainResult badmm = train_cnn_badmm(config, {});
  ASSERT_TRUE(badmm.error.empty()) << badmm.error;
  bool moved = false;
  for (const CnnConditionIterationStats& c : badmm.history.back().conditions) {
    moved |= c.mean_policy_weight != initial;
    EXPECT_FALSE(c.centred_on_policy);
  }
  EXPECT_TRUE(moved);
  // The first round is centred on the sampled controller in both; later rounds differ.
  EXPECT_NE(mirror.history.back().conditions[0].kl, badmm.history.back().conditions[0].kl);

  // policy_centre_from_iteration 2: rounds 0 and 1 are BADMM's, to the bit (training is
  // deterministic per seed), with ν moved by round 0's dual step only; round 2 is centred on π̂.
  config.badmm.trust_region = TrustRegion::kPolicy;
  config.badmm.policy_centre_from_iteration = 2;
  const CnnTrainResult late = train_cnn_badmm(config, {});
  ASSERT_TRUE(late.error.empty()) << late.error;
  ASSERT_EQ(late.history.size(), 3u);
  int late_on_policy = 0;
  for (int itr = 0; itr < 3; ++itr) {
    const std::vector<CnnConditionIterationStats>& cs = late.history[itr].conditions;
    for (size_t m = 0; m < cs.size(); ++m) {
      const CnnConditionIterationStats& c = cs[m];
      if (itr < 2) {
        EXPECT_FALSE(c.centred_on_policy) << "iteration " << itr;
        EXPECT_DOUBLE_EQ(c.kl, badmm.history[itr].conditions[m].kl) << "iteration " << itr << " condition " << m;
        EXPECT_DOUBLE_EQ(c.mean_policy_weight, badmm.history[0].conditions[m].mean_policy_weight);
      } else {
        late_on_policy += c.centred_on_policy ? 1 : 0;
        EXPECT_DOUBLE_EQ(c.mean_policy_weight, late.history[1].conditions[m].mean_policy_weight);  // no dual step
      }
    }
  }
  EXPECT_GT(late_on_policy, 0);
}

}  // namespace
}  // namespace gpsplace::host
