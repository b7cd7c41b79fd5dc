#pragma once
// A serial kinematic chain read from a URDF: the links from a base link to a tip link, the
// movable joints between them, and per moving segment the lumped inertial and collision shapes.
//
// Terms. A *segment* is a rigid group of links that move together: segment 0 is the base link
// plus every link fixed to it (static in the world); segment s >= 1 is the child link of the
// s-th movable joint plus every link fixed to it further down the chain. Segment s's frame is
// the frame of the child link of movable joint s-1 (its URDF link frame), so
//   T_base<-seg(s) = T_base<-seg(s-1) * joints[s-1].origin * Rot(joints[s-1].axis, q[s-1]).
// Only the base -> tip path is read; links hanging off the tip are ignored.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/shape.hpp"

namespace gpsplace::sim {

enum class JointType { kRevolute, kContinuous };

struct ChainJoint {
  std::string name;
  JointType type = JointType::kRevolute;
  // Parent segment frame <- joint frame at q = 0 (URDF origins of any fixed joints between the
  // previous movable joint and this one are folded in).
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit vector in the joint frame
  double lower = 0.0, upper = 0.0;  // rad; -inf/+inf for continuous joints
  double velocity_limit = 0.0;      // rad/s, > 0
  double effort_limit = 0.0;        // N·m, > 0
};

struct ChainLink {
  std::string name;
  int segment = 0;  // which segment the link belongs to (0 = static base segment)
  Eigen::Isometry3d in_segment = Eigen::Isometry3d::Identity();  // segment frame <- link frame
};

struct SegmentInertial {
  double mass = 0.0;                                     // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();         // centre of mass in the segment frame (m)
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();     // about the com, segment axes (kg·m²)
};

// The inertial of two rigid parts expressed in one frame, about their combined centre of mass
// (parallel-axis theorem: I = Σ (I_i + m_i (|r_i|² 1 − r_i r_iᵀ)), r_i = com_i − com).
SegmentInertial combine_inertials(const SegmentInertial& a, const SegmentInertial& b);

struct SegmentShape {
  Shape shape;           // pose: segment frame <- shape
  std::string link;      // URDF link it came from (for messages)
};

struct ChainModel {
  std::string source;                 // file name (or the name given to a string source)
  std::string base_link, tip_link;
  std::vector<ChainJoint> joints;     // movable joints, base to tip; n = joints.size()
  std::vector<ChainLink> links;       // links on the path, base first, tip last
  std::vector<SegmentInertial> inertials;           // n + 1 entries (entry 0: the static base)
  std::vector<std::vector<SegmentShape>> shapes;    // n + 1 entries
  int dofs() const { return static_cast<int>(joints.size()); }
};

struct ModelOptions {
  // URDF meshes cannot be simulated directly. With this option a mesh becomes a box, but only
  // when its extents are known: mesh_extents maps the mesh filename (as written in the URDF) to
  // the full edge lengths of its bounding box in mesh units, centred at the mesh origin; the box
  // is these extents times the URDF <mesh scale>. A mesh without known extents is an error.
  bool mesh_as_bounding_box = false;
  std::map<std::string, Eigen::Vector3d> mesh_extents;
};

// Reads the chain base_link -> tip_link from a URDF file. Throws ModelError naming the file and
// the element on: missing/unreadable file, malformed XML or URDF, unknown link, tip not below
// base, branching on the path, unsupported joint type (prismatic, floating, planar), a movable
// joint without <limit> velocity/effort, a moving segment without mass, unsupported geometry.
// A chain without movable joints (tip fixed to base) is valid here (dofs() == 0); the Plant
// rejects it.
ChainModel load_chain_model_file(const std::string& path, const std::string& base_link,
                                 const std::string& tip_link, const ModelOptions& options = {});

// Same from an in-memory URDF document; source_name is used in messages.
ChainModel load_chain_model_string(const std::string& urdf_xml, const std::string& source_name,
                                   const std::string& base_link, const std::string& tip_link,
                                   const ModelOptions& options = {});

// Index into model.links of the named link, or -1.
int find_link(const ChainModel& model, const std::string& name);

}  // namespace gpsplace::sim
