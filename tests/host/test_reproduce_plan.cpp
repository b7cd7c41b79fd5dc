// The reproduction's plan of linear-Gaussian runs (reproduce/lg_experiments.hpp): which task
// runs under which time weights, and that experiments sharing a run share its directory.
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "reproduce/lg_experiments.hpp"

namespace gpsplace::host {
namespace {

ReproduceOptions shipped_options(std::vector<std::string> only) {
  ReproduceOptions o;
  o.out_dir = "/tmp/unused";
  o.config_dir = std::string(GPSPLACE_SOURCE_DIR) + "/host/configs";
  o.only = std::move(only);
  return o;
}

std::set<std::string> planned(const std::vector<LgRun>& runs, const std::string& task) {
  std::set<std::string> weights;
  for (const LgRun& r : runs) {
    if (r.task == task) weights.insert(r.weights);
  }
  return weights;
}

TEST(ReproducePlan, EachTaskRunsWithItsShippedConfigsWeights) {
  const ReproduceOptions o = shipped_options({"fig4", "table5", "table6"});
  EXPECT_EQ(config_weights(o, "peg"), "paper");
  EXPECT_EQ(config_weights(o, "hanger"), "paper");
  // book.yaml ships constant weights (its comment gives the measurement).
  EXPECT_EQ(config_weights(o, "book"), "constant");
  const std::vector<LgRun> runs = plan_lg_runs(o);
  EXPECT_EQ(planned(runs, "peg"), std::set<std::string>{"paper"});
  EXPECT_EQ(planned(runs, "hanger"), std::set<std::string>{"paper"});
  EXPECT_EQ(planned(runs, "book"), std::set<std::string>{"constant"});
  EXPECT_EQ(runs.size(), 3u * 5u);  // three tasks, seeds 1-5, each run once for all three experiments
  for (const LgRun& r : runs) {
    EXPECT_EQ(r.dir, "/tmp/unused/runs/" + r.task + "_" + r.weights + "_s" + std::to_string(r.seed));
  }
}

TEST(ReproducePlan, TableTwoComparesThePegsThreeWeightFormsAndSharesThePaperRun) {
  const std::vector<LgRun> runs = plan_lg_runs(shipped_options({"table2", "table5"}));
  EXPECT_EQ(planned(runs, "peg"), (std::set<std::string>{"constant", "linear", "paper"}));
  EXPECT_EQ(planned(runs, "book"), std::set<std::string>{"constant"});
  EXPECT_EQ(runs.size(), 4u * 5u);  // peg × 3 forms and the book, seeds 1-5
}

TEST(ReproducePlan, AConfigWithoutTheKeyMeansThePapersWeights) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "gpsplace_reproduce_plan";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "book.yaml") << "task:\n  name: book\ncost:\n  alpha1: 10.0\n";
  std::ofstream(dir / "hanger.yaml") << "task:\n  name: hanger\n";
  ReproduceOptions o;
  o.config_dir = dir.string();
  EXPECT_EQ(config_weights(o, "book"), "paper");
  EXPECT_EQ(config_weights(o, "hanger"), "paper");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gpsplace::host
