// URDF -> ChainModel. urdfdom does the XML parsing; this file walks the base -> tip path,
// rejects what the ODE plant cannot simulate and lumps fixed links into their moving segment.
#include "sim/chain_model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "sim/errors.hpp"

namespace gpsplace::sim {
namespace {

// urdfdom reports why it rejected a document through console_bridge; collect those lines so
// that the ModelError can name the element instead of printing to stderr.
class CapturingOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages_.empty()) messages_ += "; ";
      messages_ += text;
    }
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

std::mutex& console_mutex() {
  static std::mutex m;
  return m;
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

std::string where(const std::string& source, const std::string& element) {
  return source + ": " + element;
}

// Converts the collision geometry of one link into shapes in the link frame.
void collect_shapes(const urdf::Link& link, const std::string& source, const ModelOptions& options,
                    std::vector<Shape>* out) {
  for (const urdf::CollisionSharedPtr& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    const Eigen::Isometry3d pose = to_isometry(c->origin);
    const urdf::Geometry& g = *c->geometry;
    switch (g.type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(g);
        out->push_back(make_box(Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z), pose));
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cy = static_cast<const urdf::Cylinder&>(g);
        out->push_back(make_cylinder(cy.radius, cy.length, pose));
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(g);
        out->push_back(make_sphere(s.radius, pose));
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(g);
        const std::string element = "link '" + link.name + "' collision mesh '" + m.filename + "'";
        if (!options.mesh_as_bounding_box) {
          throw ModelError(where(source, element) +
                           ": meshes are not supported (use box/cylinder/sphere collision "
                           "geometry, or the mesh_as_bounding_box option with known extents)");
        }
        auto it = options.mesh_extents.find(m.filename);
        if (it == options.mesh_extents.end()) {
          throw ModelError(where(source, element) +
                           ": mesh_as_bounding_box is set but the extents of this mesh are unknown");
        }
        const Eigen::Vector3d edges = it->second.cwiseProduct(
            Eigen::Vector3d(std::abs(m.scale.x), std::abs(m.scale.y), std::abs(m.scale.z)));
        out->push_back(make_box(edges, pose));
        break;
      }
    }
  }
}

// Adds a link's inertial (given in the link frame) to a segment's lumped inertial, with the
// link at pose seg <- link.
void add_inertial(const urdf::Inertial& in, const Eigen::Isometry3d& seg_from_link,
                  SegmentInertial* seg) {
  if (in.mass <= 0.0) return;
  const Eigen::Isometry3d frame = seg_from_link * to_isometry(in.origin);
  Eigen::Matrix3d local;
  local << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  SegmentInertial part;
  part.mass = in.mass;
  part.com = frame.translation();
  part.inertia = frame.linear() * local * frame.linear().transpose();
  *seg = combine_inertials(*seg, part);
}

ChainModel build_chain(const urdf::ModelInterface& urdf_model, const std::string& source,
                       const std::string& base_link, const std::string& tip_link,
                       const ModelOptions& options) {
  if (!urdf_model.getLink(base_link)) {
    throw ModelError(where(source, "link '" + base_link + "'") + ": unknown base link");
  }
  if (!urdf_model.getLink(tip_link)) {
    throw ModelError(where(source, "link '" + tip_link + "'") + ": unknown tip link");
  }
  // Walk up from the tip to the base.
  std::vector<urdf::LinkConstSharedPtr> path;
  urdf::LinkConstSharedPtr link = urdf_model.getLink(tip_link);
  while (link && link->name != base_link) {
    path.push_back(link);
    link = link->getParent();
  }
  if (!link) {
    throw ModelError(where(source, "link '" + tip_link + "'") + ": is not below base link '" +
                     base_link + "'");
  }
  path.push_back(link);
  std::reverse(path.begin(), path.end());

  ChainModel model;
  model.source = source;
  model.base_link = base_link;
  model.tip_link = tip_link;
  model.inertials.emplace_back();
  model.shapes.emplace_back();

  int segment = 0;
  Eigen::Isometry3d seg_from_link = Eigen::Isometry3d::Identity();
  for (size_t i = 0; i < path.size(); ++i) {
    const urdf::Link& l = *path[i];
    if (i > 0) {
      const urdf::Joint& j = *l.parent_joint;
      const std::string element = "joint '" + j.name + "'";
      const Eigen::Isometry3d origin = seg_from_link * to_isometry(j.parent_to_joint_origin_transform);
      switch (j.type) {
        case urdf::Joint::FIXED:
          seg_from_link = origin;
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS: {
          ChainJoint cj;
          cj.name = j.name;
          cj.type = j.type == urdf::Joint::REVOLUTE ? JointType::kRevolute : JointType::kContinuous;
          cj.origin = origin;
          const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
          if (!(axis.norm() > 1e-12)) throw ModelError(where(source, element) + ": zero axis");
          cj.axis = axis.normalized();
          if (!j.limits) {
            throw ModelError(where(source, element) +
                             ": no <limit> element (velocity and effort limits are needed by the "
                             "position servo)");
          }
          if (!(j.limits->velocity > 0.0) || !(j.limits->effort > 0.0)) {
            throw ModelError(where(source, element) +
                             ": <limit> velocity and effort must be > 0");
          }
          cj.velocity_limit = j.limits->velocity;
          cj.effort_limit = j.limits->effort;
          if (cj.type == JointType::kRevolute) {
            if (!(j.limits->lower < j.limits->upper)) {
              throw ModelError(where(source, element) + ": <limit> lower must be < upper");
            }
            cj.lower = j.limits->lower;
            cj.upper = j.limits->upper;
          } else {
            cj.lower = -std::numeric_limits<double>::infinity();
            cj.upper = std::numeric_limits<double>::infinity();
          }
          model.joints.push_back(cj);
          ++segment;
          model.inertials.emplace_back();
          model.shapes.emplace_back();
          seg_from_link = Eigen::Isometry3d::Identity();
          break;
        }
        case urdf::Joint::PRISMATIC:
        case urdf::Joint::FLOATING:
        case urdf::Joint::PLANAR:
        default: {
          const char* type = j.type == urdf::Joint::PRISMATIC  ? "prismatic"
                             : j.type == urdf::Joint::FLOATING ? "floating"
                             : j.type == urdf::Joint::PLANAR   ? "planar"
                                                               : "unknown";
          throw ModelError(where(source, element) + ": unsupported joint type '" + type +
                           "' (only revolute, continuous and fixed joints are simulated)");
        }
      }
    }
    if (i + 1 < path.size() && l.child_joints.size() > 1) {
      throw ModelError(where(source, "link '" + l.name + "'") + ": the chain branches here (" +
                       std::to_string(l.child_joints.size()) +
                       " child joints); only serial chains are supported");
    }
    model.links.push_back(ChainLink{l.name, segment, seg_from_link});
    if (l.inertial) add_inertial(*l.inertial, seg_from_link, &model.inertials[segment]);
    std::vector<Shape> shapes;
    collect_shapes(l, source, options, &shapes);
    for (Shape& s : shapes) {
      s.pose = seg_from_link * s.pose;
      model.shapes[segment].push_back(SegmentShape{s, l.name});
    }
  }
  for (int s = 1; s <= model.dofs(); ++s) {
    if (!(model.inertials[s].mass > 0.0)) {
      throw ModelError(where(source, "link '" + model.joints[s - 1].name + "' child") +
                       ": moving links after joint '" + model.joints[s - 1].name +
                       "' have no <inertial> mass");
    }
  }
  return model;
}

template <typename Parse>
ChainModel parse_and_build(Parse parse, const std::string& source, const std::string& base_link,
                           const std::string& tip_link, const ModelOptions& options) {
  urdf::ModelInterfaceSharedPtr parsed;
  CapturingOutput capture;
  {
    std::lock_guard<std::mutex> lock(console_mutex());
    console_bridge::useOutputHandler(&capture);
    try {
      parsed = parse();
    } catch (const std::exception& e) {
      console_bridge::restorePreviousOutputHandler();
      throw ModelError(where(source, "document") + ": " + e.what());
    }
    console_bridge::restorePreviousOutputHandler();
  }
  if (!parsed) {
    std::string detail = capture.messages().empty() ? "urdfdom rejected the document"
                                                    : capture.messages();
    throw ModelError(where(source, "document") + ": malformed URDF: " + detail);
  }
  return build_chain(*parsed, source, base_link, tip_link, options);
}

}  // namespace

ChainModel load_chain_model_file(const std::string& path, const std::string& base_link,
                                 const std::string& tip_link, const ModelOptions& options) {
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": cannot open URDF file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string xml = buffer.str();
  return parse_and_build([&xml] { return urdf::parseURDF(xml); }, path, base_link, tip_link,
                         options);
}

ChainModel load_chain_model_string(const std::string& urdf_xml, const std::string& source_name,
                                   const std::string& base_link, const std::string& tip_link,
                                   const ModelOptions& options) {
  return parse_and_build([&urdf_xml] { return urdf::parseURDF(urdf_xml); }, source_name,
                         base_link, tip_link, options);
}

SegmentInertial combine_inertials(const SegmentInertial& a, const SegmentInertial& b) {
  if (a.mass <= 0.0) return b;
  if (b.mass <= 0.0) return a;
  SegmentInertial out;
  out.mass = a.mass + b.mass;
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  auto shift = [](double m, const Eigen::Vector3d& r) {
    return Eigen::Matrix3d(m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()));
  };
  out.inertia = a.inertia + shift(a.mass, a.com - out.com) + b.inertia + shift(b.mass, b.com - out.com);
  return out;
}

int find_link(const ChainModel& model, const std::string& name) {
  for (size_t i = 0; i < model.links.size(); ++i) {
    if (model.links[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace gpsplace::sim
