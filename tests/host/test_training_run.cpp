// A short training run end to end: samples through the runtime, dynamics, cost, KL step; the
// result is bit-identical for a seed whatever the thread count; dumps load in numpy with the
// documented shapes; the CLI writes the run directory and eval reports JSON.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "train/evaluate.hpp"
#include "train/iteration_dump.hpp"
#include "train/lg_trainer.hpp"
#include "train/train_config.hpp"

namespace gpsplace::host {
namespace {

// ctest runs the tests of one binary as parallel processes: every path carries the process id.
std::string unique_temp(const std::string& name) {
  return ::testing::TempDir() + "gpsplace_" + std::to_string(::getpid()) + "_" + name;
}

TrainConfig short_peg_config(int threads) {
  TrainConfig c = default_train_config("peg");
  c.iterations = 2;
  c.samples_per_condition = 3;
  c.threads = threads;
  c.seed = 11;
  return c;
}

TEST(TrainingRun, DeterministicAcrossThreadCounts) {
  const TrainResult a = train_lg(short_peg_config(1), {});
  const TrainResult b = train_lg(short_peg_config(2), {});
  ASSERT_TRUE(a.error.empty()) << a.error;
  ASSERT_EQ(a.history.size(), 2u);
  EXPECT_EQ(a.blob, b.blob);
  for (const auto& s : a.history) {
    for (const auto& c : s.conditions) {
      EXPECT_TRUE(std::isfinite(c.mean_cost));
      EXPECT_GT(c.eta, 0.0);
      EXPECT_GT(c.kl, 0.0);
    }
  }
}

TEST(TrainingRun, DumpsLoadInNumpyWithDocumentedShapes) {
  if (std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0) GTEST_SKIP() << "no numpy";
  const std::string dir = unique_temp("gpsplace_dump");
  std::filesystem::remove_all(dir);
  TrainConfig c = short_peg_config(2);
  c.iterations = 1;
  TrainCallbacks cb;
  cb.on_dump = [&](int itr, int m, const ConditionIterationData& d) { write_iteration_dump(dir, itr, m, d); };
  ASSERT_TRUE(train_lg(c, cb).error.empty());
  const std::string script =
      "import numpy as np, sys\n"
      "d = '" + dir + "/itr_000/cond_0/'\n"
      "N, T, dX, dU = 3, 21, 30, 6\n"
      "D = dX + dU + dX\n"
      "want = {'X': (N,T,dX), 'U': (N,T,dU), 'Fm': (T,dX,dX+dU), 'fv': (T,dX), 'dyn_covar': (T,dX,dX),\n"
      "  'prior_mu0': (T-1,D), 'prior_Phi': (T-1,D,D), 'prior_m': (T-1,), 'prior_n0': (T-1,),\n"
      "  'Cm': (T,dX+dU,dX+dU), 'cv': (T,dX+dU), 'cc': (T,), 'x0mu': (dX,), 'x0sigma': (dX,dX),\n"
      "  'prev_K': (T,dU,dX), 'prev_k': (T,dU), 'prev_pol_covar': (T,dU,dU), 'K': (T,dU,dX), 'k': (T,dU),\n"
      "  'pol_covar': (T,dU,dU), 'eta': (), 'kl_epsilon': (), 'kl': ()}\n"
      "for name, shape in want.items():\n"
      "  a = np.load(d + name + '.npy')\n"
      "  assert a.dtype == np.float64, name\n"
      "  assert a.shape == shape, (name, a.shape, shape)\n"
      "  assert np.all(np.isfinite(a)), name\n"
      "assert float(np.load(d + 'eta.npy')) > 0\n";
  const std::string script_path = dir + "/check.py";
  std::ofstream(script_path) << script;
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script_path).c_str()), 0);
}

std::string run_cli(const std::string& args, int* exit_code) {
  const std::string out_path = unique_temp("cli_out.txt");
  const std::string cmd = std::string(GPSPLACE_CLI) + " " + args + " >" + out_path + " 2>&1";
  const int rc = std::system(cmd.c_str());
  *exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(out_path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(TrainingRun, CliTrainThenEval) {
  const std::string dir = unique_temp("gpsplace_cli_run");
  std::filesystem::remove_all(dir);
  int rc = 0;
  const std::string config = std::string(GPSPLACE_SOURCE_DIR) + "/host/configs/peg.yaml";
  std::string out = run_cli("train --config " + config + " --out " + dir + " --iterations 1", &rc);
  ASSERT_EQ(rc, 0) << out;
  for (const char* f : {"controller.blob", "log.csv", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(dir + "/summary.json"));
  EXPECT_EQ(summary["iterations_completed"], 1);
  EXPECT_EQ(summary["task"], "peg");

  out = run_cli("eval --blob " + dir + "/controller.blob --config " + config + " --condition 1 --json", &rc);
  ASSERT_EQ(rc, 0) << out;
  const nlohmann::json report = nlohmann::json::parse(out);
  EXPECT_EQ(report["task"], "peg");
  EXPECT_EQ(report["policy"], "lg");
  ASSERT_EQ(report["runs"].size(), 1u);
  EXPECT_EQ(report["runs"][0]["condition"], 1);
  EXPECT_TRUE(report["runs"][0]["attitude_error_deg"].is_null());
  EXPECT_GT(report["mean_placement_error_cm"].get<double>(), 0.0);

  // A blob trained for the peg is refused by the book task (other conditions and targets).
  out = run_cli("eval --blob " + dir + "/controller.blob --task book --json", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("task config"), std::string::npos) << out;
}

TEST(TrainingRun, CliBadInputExitsTwo) {
  int rc = 0;
  std::string out = run_cli("eval --blob /nonexistent.blob --task peg", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("/nonexistent.blob"), std::string::npos) << out;
  out = run_cli("eval --blob /dev/null --task drawer", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("drawer"), std::string::npos) << out;
  out = run_cli("train --config /nonexistent.yaml --out " + unique_temp("x"), &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("/nonexistent.yaml"), std::string::npos) << out;
  // A file that is not a blob names the loader's status.
  const std::string junk = unique_temp("junk.blob");
  std::ofstream(junk) << "this is not a parameter blob, just text long enough for a header....";
  out = run_cli("eval --blob " + junk + " --task peg", &rc);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(out.find("kBadMagic"), std::string::npos) << out;
}

}  // namespace
}  // namespace gpsplace::host
