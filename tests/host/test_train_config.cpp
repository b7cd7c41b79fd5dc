// Config files: every bad or unknown key is refused with a message naming the file and the key.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "config/yaml_section.hpp"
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

TEST(TrainConfig, MissingAndMalformedFiles) {
  EXPECT_NE(load_error("/nonexistent/gpsplace.yaml").find("cannot open"), std::string::npos);
  EXPECT_NE(load_error(write_temp("malformed.yaml", "train: [1, 2\n")).find("not valid YAML"), std::string::npos);
}

TEST(TrainConfig, UnknownTaskName) {
  EXPECT_THROW(default_train_config("drawer"), ConfigError);
}

}  // namespace
}  // namespace gpsplace::host
