// YAML scene config: defaults, overrides, and errors that name the file, the key and the line.
#include <string>

#include <gtest/gtest.h>

#include "sim/config_yaml.hpp"
#include "sim/errors.hpp"
#include "sim/plant.hpp"

namespace gpsplace::sim {
namespace {

SceneConfig parse(const std::string& text) { return parse_scene_config(YAML::Load(text), "scene.yaml"); }

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigYaml, EmptySectionsGiveTheDefaults) {
  const SceneConfig s = parse("other: 1\n");
  EXPECT_EQ(s.task.kind, TaskKind::kPeg);
  EXPECT_EQ(s.task.targets.size(), 4u);
  EXPECT_DOUBLE_EQ(s.plant.physics_dt, 0.001);
  EXPECT_EQ(s.plant.horizon, 20);
}

TEST(ConfigYaml, OverridesPlantAndTask) {
  const SceneConfig s = parse(R"(
plant:
  control_period: 0.05
  horizon: 30
  step_method: quick_step
  servo: {gain: 20}
  contact: {friction: 0.6}
  camera: {width: 64, height: 48, look_at: [-0.7, -0.1, 0.2], supersampling: 4}
task:
  name: book
  targets: [[-0.7, -0.16, 0.02], [-0.6, -0.2, 0.02]]
  attitudes_deg: [30, 90]
  book: {clearance: 0.008}
)");
  EXPECT_DOUBLE_EQ(s.plant.control_period, 0.05);
  EXPECT_EQ(s.plant.horizon, 30);
  EXPECT_EQ(s.plant.step_method, StepMethod::kQuickStep);
  EXPECT_DOUBLE_EQ(s.plant.servo.gain, 20.0);
  EXPECT_DOUBLE_EQ(s.plant.contact.friction, 0.6);
  EXPECT_EQ(s.plant.camera.width, 64);
  EXPECT_EQ(s.plant.camera.supersampling, 4);
  ASSERT_TRUE(s.plant.camera.look_at.has_value());
  EXPECT_EQ(s.task.kind, TaskKind::kBook);
  ASSERT_EQ(s.task.targets.size(), 2u);
  EXPECT_NEAR(s.task.attitudes_rad[1], 3.14159265358979323846 / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s.task.book.clearance, 0.008);
  Plant plant(s.plant, s.task);  // the parsed config is usable
  EXPECT_EQ(plant.num_conditions(), 2);
}

TEST(ConfigYaml, CnnSquareLayout) {
  const SceneConfig s = parse("task: {name: peg, layout: cnn_square, square_side: 0.2}\n");
  Plant plant(s.plant, s.task);
  ASSERT_EQ(plant.num_conditions(), 4);
  EXPECT_NEAR((plant.condition(0).target - plant.condition(2).target).norm(), 0.2 * std::sqrt(2.0), 1e-12);
}

TEST(ConfigYaml, UnknownKeysAreNamed) {
  std::string msg = error_of("plant:\n  contact:\n    frictoin: 0.3\n");
  EXPECT_NE(msg.find("scene.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("plant.contact"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'frictoin'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
  msg = error_of("task:\n  name: peg\n  colour: red\n");
  EXPECT_NE(msg.find("'colour'"), std::string::npos) << msg;
}

TEST(ConfigYaml, WrongTypesAndRangesAreNamed) {
  std::string msg = error_of("plant:\n  physics_dt: fast\n");
  EXPECT_NE(msg.find("plant.physics_dt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("a number"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'fast'"), std::string::npos) << msg;
  msg = error_of("plant:\n  horizon: -3\n");
  EXPECT_NE(msg.find("plant.horizon"), std::string::npos) << msg;
  msg = error_of("task:\n  name: shelf\n");
  EXPECT_NE(msg.find("task.name"), std::string::npos) << msg;
  EXPECT_NE(msg.find("peg, book or hanger"), std::string::npos) << msg;
  msg = error_of("task:\n  targets: [[1, 2]]\n");
  EXPECT_NE(msg.find("task.targets"), std::string::npos) << msg;
  msg = error_of("task:\n  name: book\n  attitudes_deg: [30]\n");
  EXPECT_NE(msg.find("task.attitudes_deg"), std::string::npos) << msg;
  msg = error_of("plant:\n  camera: {supersampling: 9}\n");
  EXPECT_NE(msg.find("plant.camera.supersampling"), std::string::npos) << msg;
  msg = error_of("plant: 3\n");
  EXPECT_NE(msg.find("plant"), std::string::npos) << msg;
}

TEST(ConfigYaml, PlantRejectsInconsistentValues) {
  SceneConfig s = parse("plant: {control_period: 0.0105}\n");
  EXPECT_THROW(Plant(s.plant, s.task), ConfigError);  // not a multiple of physics_dt
  s = parse("other: 1\n");
  s.plant.camera.supersampling = 0;
  EXPECT_THROW(Plant(s.plant, s.task), ConfigError);
  s = parse("task: {start_q: [0, 1, 2]}\n");
  try {
    Plant plant(s.plant, s.task);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("start_q"), std::string::npos);
  }
}

TEST(ConfigYaml, MissingFileIsAConfigError) {
  EXPECT_THROW(load_scene_config("/nonexistent/scene.yaml"), ConfigError);
}

}  // namespace
}  // namespace gpsplace::sim
