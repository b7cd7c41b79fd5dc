// URDF input errors give a ModelError naming the file and the element; the CLI exits with 2.
#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "sim/chain_model.hpp"
#include "sim/errors.hpp"

namespace gpsplace::sim {
namespace {

// A two-joint arm; `joint2_type` and `link2_geometry` are spliced in.
std::string two_link_urdf(const std::string& joint2_type, const std::string& link2_geometry) {
  return R"(<?xml version="1.0"?>
<robot name="toy">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.1 0.1 0.3"/></geometry></collision>
  </link>
  <link name="l2">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry>)" + link2_geometry + R"(</geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="10"/>
  </joint>
  <joint name="j2" type=")" + joint2_type + R"(">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="10"/>
  </joint>
</robot>
)";
}

std::string error_of(const std::string& xml, const std::string& tip, const ModelOptions& options = {}) {
  try {
    load_chain_model_string(xml, "toy.urdf", "base", tip, options);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(UrdfErrors, ValidToyArmLoads) {
  const ChainModel m = load_chain_model_string(two_link_urdf("revolute", "<sphere radius=\"0.05\"/>"),
                                               "toy.urdf", "base", "l2");
  EXPECT_EQ(m.dofs(), 2);
  ASSERT_EQ(m.shapes[2].size(), 1u);
  EXPECT_EQ(m.shapes[2][0].shape.type, ShapeType::kSphere);
  const ChainModel c = load_chain_model_string(two_link_urdf("continuous", "<cylinder radius=\"0.05\" length=\"0.2\"/>"),
                                               "toy.urdf", "base", "l2");
  EXPECT_TRUE(std::isinf(c.joints[1].upper));
}

TEST(UrdfErrors, MissingFileNamesTheFile) {
  try {
    load_chain_model_file("/nonexistent/arm.urdf", "base", "tip");
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/arm.urdf"), std::string::npos) << e.what();
  }
}

TEST(UrdfErrors, MalformedXmlNamesTheFile) {
  const std::string msg = error_of("<robot name=\"x\"><link name=\"a\">", "a");
  EXPECT_NE(msg.find("toy.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("malformed"), std::string::npos) << msg;
}

TEST(UrdfErrors, UnknownLinkIsNamed) {
  const std::string msg = error_of(two_link_urdf("revolute", "<sphere radius=\"0.05\"/>"), "gripper");
  EXPECT_NE(msg.find("link 'gripper'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("toy.urdf"), std::string::npos) << msg;
}

TEST(UrdfErrors, UnsupportedJointTypesAreNamed) {
  for (const std::string type : {"prismatic", "floating", "planar"}) {
    const std::string msg = error_of(two_link_urdf(type, "<sphere radius=\"0.05\"/>"), "l2");
    EXPECT_NE(msg.find("joint 'j2'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(type), std::string::npos) << msg;
  }
}

TEST(UrdfErrors, MeshNeedsTheOptionAndKnownExtents) {
  const std::string xml = two_link_urdf("revolute", "<mesh filename=\"wrist.stl\" scale=\"2 2 2\"/>");
  std::string msg = error_of(xml, "l2");
  EXPECT_NE(msg.find("link 'l2'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("wrist.stl"), std::string::npos) << msg;
  ModelOptions options;
  options.mesh_as_bounding_box = true;
  msg = error_of(xml, "l2", options);
  EXPECT_NE(msg.find("extents"), std::string::npos) << msg;
  options.mesh_extents["wrist.stl"] = Eigen::Vector3d(0.1, 0.2, 0.3);
  const ChainModel m = load_chain_model_string(xml, "toy.urdf", "base", "l2", options);
  ASSERT_EQ(m.shapes[2].size(), 1u);
  EXPECT_EQ(m.shapes[2][0].shape.type, ShapeType::kBox);
  EXPECT_NEAR(m.shapes[2][0].shape.size.z(), 0.6, 1e-12);
}

TEST(UrdfErrors, BranchingChainIsNamed) {
  std::string xml = two_link_urdf("revolute", "<sphere radius=\"0.05\"/>");
  const std::string extra = R"(<link name="camera"/>
  <joint name="cam_mount" type="fixed"><parent link="l1"/><child link="camera"/></joint>
</robot>)";
  xml.replace(xml.find("</robot>"), 8, extra);
  const std::string msg = error_of(xml, "l2");
  EXPECT_NE(msg.find("link 'l1'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("branches"), std::string::npos) << msg;
}

int run_cli(const std::string& args) {
  const std::string cmd = std::string(GPSPLACE_CLI_PATH) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(UrdfErrors, CliExitsWithTwoOnBadUrdf) {
  EXPECT_EQ(run_cli("sim fk --urdf /nonexistent/arm.urdf --link tool0 --q 0,0,0,0,0,0 --json"), 2);
  const std::string path = ::testing::TempDir() + "/prismatic.urdf";
  std::ofstream(path) << two_link_urdf("prismatic", "<sphere radius=\"0.05\"/>");
  EXPECT_EQ(run_cli("sim fk --urdf " + path + " --base base --link l2 --q 0,0 --json"), 2);
  EXPECT_EQ(run_cli("sim fk --link nowhere --q 0,0,0,0,0,0"), 2);
  EXPECT_EQ(run_cli("sim fk --link tool0 --q 0,0,0"), 2);  // wrong number of joint angles
  EXPECT_EQ(run_cli("sim fk --link tool0 --q 0,0,0,0,0,0 --json"), 0);
}

}  // namespace
}  // namespace gpsplace::sim
