// Config files: every bad or unknown key is refused with a message naming the file and the key.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "config/yaml_section.hpp"
#include "train/lg_trainer.hpp"
#include "train/train_config.hpp"

namespace gpsplace::host {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string load_error(const std::string& path) {
  try {
    load_train_config(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(TrainConfig, ShippedConfigsLoad) {
  for (const char* name : {"peg", "book", "hanger"}) {
    const std::string path = std::string(GPSPLACE_SOURCE_DIR) + "/host/configs/" + name + ".yaml";
    TrainConfig c;
    ASSERT_NO_THROW(c = load_train_config(path)) << path;
    EXPECT_EQ(c.source_file, path);
    EXPECT_GT(c.iterations, 0);
  }
  const TrainConfig peg = load_train_config(std::string(GPSPLACE_SOURCE_DIR) + "/host/configs/peg.yaml");
  EXPECT_EQ(peg.cost.alpha1, 10.0);
  EXPECT_EQ(peg.cost.alpha2, 0.1);
  EXPECT_EQ(peg.cost.rho, 1e-5);
  EXPECT_EQ(peg.cost.final_weight, 10.0);
  EXPECT_EQ(peg.cost.weights, gps::TimeWeightMode::kPaper);
}

TEST(TrainConfig, UnknownKeyNamesFileAndKey) {
  const std::string path = write_temp("unknown_key.yaml", "cost:\n  alpha1: 10\n  alhpa2: 0.1\n");
  const std::string e = load_error(path);
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("cost.alhpa2"), std::string::npos) << e;
}

TEST(TrainConfig, UnknownTopLevelSection) {
  const std::string e = load_error(write_temp("unknown_section.yaml", "trian:\n  iterations: 3\n"));
  EXPECT_NE(e.find("trian"), std::string::npos) << e;
}

TEST(TrainConfig, BadValuesAreNamed) {
  EXPECT_NE(load_error(write_temp("bad_weights.yaml", "cost:\n  weights: quadratic\n")).find("cost.weights"),
            std::string::npos);
  EXPECT_NE(load_error(write_temp("bad_iter.yaml", "train:\n  iterations: -1\n")).find("train.iterations"),
            std::string::npos);
  EXPECT_NE(load_error(write_temp("bad_type.yaml", "train:\n  seed: abc\n")).find("train.seed"),
            std::string::npos);
  EXPECT_NE(load_error(write_temp("bad_step.yaml", "traj_opt:\n  min_step_mult: 5\n  max_step_mult: 1\n"))
                .find("traj_opt.min_step_mult"),
            std::string::npos);
}

// cost.approach: off by default; its keys are read and range-checked (steps within the
// horizon), and the cost of a condition then weighs the states x_1 … x_steps towards the
// targets raised by the height.
TEST(TrainConfig, ApproachWaypointKeysAndCost) {
  const TrainConfig plain = load_train_config(std::string(GPSPLACE_SOURCE_DIR) + "/host/configs/peg.yaml");
  EXPECT_EQ(plain.cost.approach_steps, 0);
  const TrainConfig c = load_train_config(write_temp(
      "approach.yaml", "plant:\n  horizon: 6\ncost:\n  approach: {height: 0.07, steps: 3, weight: 2.5}\n"));
  EXPECT_EQ(c.cost.approach_height, 0.07);
  EXPECT_EQ(c.cost.approach_steps, 3);
  EXPECT_EQ(c.cost.approach_weight, 2.5);
  EXPECT_NE(load_error(write_temp("approach_long.yaml", "plant:\n  horizon: 6\ncost:\n  approach: {steps: 7}\n"))
                .find("cost.approach.steps"),
            std::string::npos);
  EXPECT_NE(load_error(write_temp("approach_none.yaml", "cost:\n  approach: {height: 0.05}\n"))
                .find("cost.approach.steps"),
            std::string::npos);
  EXPECT_NE(load_error(write_temp("approach_key.yaml", "cost:\n  approach: {steps: 2, hieght: 0.05}\n"))
                .find("cost.approach.hieght"),
            std::string::npos);

  DeploymentInfo info;
  info.joint_lower = Eigen::VectorXd::Zero(2);
  info.point_offsets = {Eigen::Vector3d::Zero()};
  info.condition_targets = {{Eigen::Vector3d(0.5, 0.1, 0.2)}};
  const gps::PlacementCostConfig cost = condition_cost_config(c, info, 0, 6);
  EXPECT_EQ(cost.approach_offset, Eigen::Vector3d(0.0, 0.0, 0.07));
  ASSERT_EQ(cost.approach_weights.size(), 7);  // the T + 1 states
  EXPECT_EQ(cost.approach_weights, (Eigen::VectorXd(7) << 0.0, 2.5, 2.5, 2.5, 0.0, 0.0, 0.0).finished());
  EXPECT_EQ(condition_cost_config(plain, info, 0, 6).approach_weights.size(), 0);
}

TEST(TrainConfig, MissingAndMalformedFiles) {
  EXPECT_NE(load_error("/nonexistent/gpsplace.yaml").find("cannot open"), std::string::npos);
  EXPECT_NE(load_error(write_temp("malformed.yaml", "train: [1, 2\n")).find("not valid YAML"), std::string::npos);
}

TEST(TrainConfig, UnknownTaskName) {
  EXPECT_THROW(default_train_config("drawer"), ConfigError);
}

}  // namespace
}  // namespace gpsplace::host
