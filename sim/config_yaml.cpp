#include "sim/config_yaml.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "sim/errors.hpp"
#include "sim/math_constants.hpp"

namespace gpsplace::sim {
namespace {

// One YAML map being read: remembers which keys were consumed so the rest can be rejected.
class Section {
 public:
  Section(const YAML::Node& node, const std::string& source, const std::string& path)
      : node_(node), source_(source), path_(path) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) fail_here("a map");
  }

  bool has(const std::string& key) {
    if (!node_ || node_.IsNull()) return false;
    seen_.insert(key);
    return static_cast<bool>(get(key));
  }

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const {
    const YAML::Node v = get(key);
    std::ostringstream msg;
    msg << source_ << ": " << full(key);
    if (v) msg << " (line " << v.Mark().line + 1 << ")";
    msg << ": expected " << expected;
    if (v && v.IsScalar()) msg << ", got '" << v.Scalar() << "'";
    throw ConfigError(msg.str());
  }

  void number(const std::string& key, double* out, double lo, double hi) {
    if (!has(key)) return;
    const YAML::Node v = get(key);
    double x = 0.0;
    if (!v.IsScalar() || !YAML::convert<double>::decode(v, x) || !std::isfinite(x)) fail(key, "a number");
    if (x < lo || x > hi) fail(key, range(lo, hi));
    *out = x;
  }

  void integer(const std::string& key, int* out, int lo, int hi) {
    if (!has(key)) return;
    const YAML::Node v = get(key);
    long long x = 0;
    if (!v.IsScalar() || !YAML::convert<long long>::decode(v, x)) fail(key, "an integer");
    if (x < lo || x > hi) fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    *out = static_cast<int>(x);
  }

  void boolean(const std::string& key, bool* out) {
    if (!has(key)) return;
    bool x = false;
    if (!get(key).IsScalar() || !YAML::convert<bool>::decode(get(key), x)) fail(key, "true or false");
    *out = x;
  }

  void text(const std::string& key, std::string* out) {
    if (!has(key)) return;
    if (!get(key).IsScalar() || get(key).Scalar().empty()) fail(key, "a non-empty string");
    *out = get(key).Scalar();
  }

  std::vector<double> numbers(const std::string& key, size_t min_size, size_t max_size) {
    const YAML::Node v = get(key);
    if (!v.IsSequence() || v.size() < min_size || v.size() > max_size) {
      fail(key, min_size == max_size ? "a list of " + std::to_string(min_size) + " numbers"
                                     : "a list of numbers");
    }
    std::vector<double> out;
    for (const YAML::Node& e : v) {
      double x = 0.0;
      if (!e.IsScalar() || !YAML::convert<double>::decode(e, x) || !std::isfinite(x)) {
        fail(key, "a list of numbers");
      }
      out.push_back(x);
    }
    return out;
  }

  void vector3(const std::string& key, Eigen::Vector3d* out) {
    if (!has(key)) return;
    const std::vector<double> v = numbers(key, 3, 3);
    *out = Eigen::Vector3d(v[0], v[1], v[2]);
  }

  void optional_vector3(const std::string& key, std::optional<Eigen::Vector3d>* out) {
    if (!has(key)) return;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    vector3(key, &v);
    *out = v;
  }

  Section section(const std::string& key) {
    has(key);
    return Section(node_ ? get(key) : YAML::Node(), source_, full(key));
  }

  YAML::Node raw(const std::string& key) {
    has(key);
    return get(key);
  }

  void reject_unknown_keys() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (seen_.count(key) == 0) {
        throw ConfigError(source_ + ": " + (path_.empty() ? "" : path_ + ": ") + "unknown key '" +
                          key + "' (line " + std::to_string(kv.first.Mark().line + 1) + ")");
      }
    }
  }

  const std::string& source() const { return source_; }
  // Const lookup: yaml-cpp's non-const operator[] may insert the key.
  YAML::Node get(const std::string& key) const {
    const YAML::Node& n = node_;
    return n[key];
  }
  std::string full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  [[noreturn]] void fail_here(const std::string& expected) const {
    throw ConfigError(source_ + ": " + path_ + " (line " + std::to_string(node_.Mark().line + 1) +
                      "): expected " + expected);
  }
  static std::string range(double lo, double hi) {
    std::ostringstream s;
    s << "a number in [" << lo << ", " << hi << "]";
    return s.str();
  }

  YAML::Node node_;
  std::string source_, path_;
  std::set<std::string> seen_;
};

constexpr double kBig = 1e9;

std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

void read_plant(Section s, PlantConfig* p) {
  if (s.has("urdf")) {
    std::string urdf;
    s.text("urdf", &urdf);
    p->urdf_path = (!urdf.empty() && urdf[0] == '/') ? urdf : folder_of(s.source()) + urdf;
  }
  s.text("base_link", &p->base_link);
  s.text("tip_link", &p->tip_link);
  s.boolean("mesh_as_bounding_box", &p->model_options.mesh_as_bounding_box);
  if (s.has("mesh_extents")) {
    Section m = s.section("mesh_extents");
    const YAML::Node node = s.raw("mesh_extents");
    if (!node.IsMap()) s.fail("mesh_extents", "a map of mesh filename to [x, y, z]");
    for (const auto& kv : node) {
      const std::string file = kv.first.as<std::string>();
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      m.vector3(file, &e);
      if (!(e.minCoeff() > 0.0)) m.fail(file, "three positive extents");
      p->model_options.mesh_extents[file] = e;
    }
  }
  s.number("physics_dt", &p->physics_dt, 1e-5, 0.01);
  s.number("control_period", &p->control_period, 1e-5, 10.0);
  s.integer("horizon", &p->horizon, 1, 100000);
  s.vector3("gravity", &p->gravity);
  if (s.has("step_method")) {
    std::string m;
    s.text("step_method", &m);
    if (m == "world_step") p->step_method = StepMethod::kWorldStep;
    else if (m == "quick_step") p->step_method = StepMethod::kQuickStep;
    else s.fail("step_method", "world_step or quick_step");
  }
  s.integer("quickstep_iterations", &p->quickstep_iterations, 1, 10000);
  s.number("world_cfm", &p->world_cfm, 0.0, 1.0);
  s.number("world_erp", &p->world_erp, 1e-6, 1.0);
  s.boolean("self_collision", &p->self_collision);
  {
    Section servo = s.section("servo");
    servo.number("gain", &p->servo.gain, 1e-6, kBig);
    servo.reject_unknown_keys();
  }
  {
    Section c = s.section("contact");
    c.number("surface_layer", &p->contact.surface_layer, 0.0, 0.1);
    c.number("max_correcting_vel", &p->contact.max_correcting_vel, 1e-9, 100.0);
    c.number("soft_cfm", &p->contact.soft_cfm, 0.0, 1.0);
    c.number("soft_erp", &p->contact.soft_erp, 1e-6, 1.0);
    c.number("friction", &p->contact.friction, 0.0, 100.0);
    c.integer("max_contacts_per_pair", &p->contact.max_contacts_per_pair, 1, 64);
    c.reject_unknown_keys();
  }
  {
    Section c = s.section("camera");
    CameraConfig& cam = p->camera;
    c.integer("width", &cam.width, 1, 4096);
    c.integer("height", &cam.height, 1, 4096);
    c.number("fx", &cam.fx, 1e-6, kBig);
    c.number("fy", &cam.fy, 1e-6, kBig);
    c.number("cx", &cam.cx, -kBig, kBig);
    c.number("cy", &cam.cy, -kBig, kBig);
    c.optional_vector3("position", &cam.position);
    c.optional_vector3("look_at", &cam.look_at);
    c.vector3("up", &cam.up);
    c.vector3("default_offset", &cam.default_offset);
    c.number("near_clip", &cam.near_clip, 1e-6, 100.0);
    c.integer("supersampling", &cam.supersampling, 1, 8);
    c.reject_unknown_keys();
  }
  s.reject_unknown_keys();
}

void read_peg(Section s, PegGeometry* g) {
  s.number("radius", &g->radius, 1e-4, 1.0);
  s.number("length", &g->length, 1e-3, 2.0);
  s.number("grasp_offset", &g->grasp_offset, 0.0, 1.0);
  s.number("clearance", &g->clearance, 1e-5, 0.1);
  s.number("depth", &g->depth, 1e-3, 1.0);
  s.number("block_size", &g->block_size, 1e-3, 2.0);
  s.number("floor_thickness", &g->floor_thickness, 1e-3, 1.0);
  s.number("mass", &g->mass, 1e-4, 100.0);
  s.reject_unknown_keys();
}

void read_book(Section s, BookGeometry* g) {
  s.number("thickness", &g->thickness, 1e-3, 1.0);
  s.number("length", &g->length, 1e-3, 2.0);
  s.number("height", &g->height, 1e-3, 2.0);
  s.number("grasp_offset", &g->grasp_offset, 0.0, 1.0);
  s.number("clearance", &g->clearance, 1e-5, 0.2);
  s.number("partition_thickness", &g->partition_thickness, 1e-3, 1.0);
  s.number("partition_length", &g->partition_length, 1e-3, 2.0);
  s.number("partition_height", &g->partition_height, 1e-3, 2.0);
  s.number("board_size", &g->board_size, 1e-3, 4.0);
  s.number("board_thickness", &g->board_thickness, 1e-3, 1.0);
  s.number("mass", &g->mass, 1e-4, 100.0);
  s.reject_unknown_keys();
}

void read_hanger(Section s, HangerGeometry* g) {
  s.number("rail_radius", &g->rail_radius, 1e-4, 0.5);
  s.number("rail_length", &g->rail_length, 1e-3, 4.0);
  s.number("clearance", &g->clearance, 1e-5, 0.2);
  s.number("wire", &g->wire, 1e-4, 0.2);
  s.number("hook_depth", &g->hook_depth, 1e-3, 1.0);
  s.number("stem_length", &g->stem_length, 1e-3, 2.0);
  s.number("shoulder_width", &g->shoulder_width, 1e-3, 2.0);
  s.number("grasp_offset", &g->grasp_offset, 0.0, 1.0);
  s.number("mass", &g->mass, 1e-4, 100.0);
  s.reject_unknown_keys();
}

void read_task(Section s, TaskConfig* t) {
  if (s.has("name")) {
    std::string name;
    s.text("name", &name);
    TaskKind kind;
    if (!parse_task_kind(name, &kind)) s.fail("name", "peg, book or hanger");
    *t = make_default_task_config(kind);
  }
  if (s.has("start_q")) t->start_q = s.numbers("start_q", 1, 64);
  if (s.has("layout")) {
    std::string layout;
    s.text("layout", &layout);
    if (layout == "list") t->layout = TargetLayout::kList;
    else if (layout == "cnn_square") t->layout = TargetLayout::kCnnSquare;
    else s.fail("layout", "list or cnn_square");
  }
  if (s.has("targets")) {
    const YAML::Node v = s.raw("targets");
    if (!v.IsSequence() || v.size() == 0) s.fail("targets", "a non-empty list of [x, y, z]");
    t->targets.clear();
    for (const YAML::Node& e : v) {
      double xyz[3];
      if (!e.IsSequence() || e.size() != 3) s.fail("targets", "a list of [x, y, z] (m)");
      for (int i = 0; i < 3; ++i) {
        if (!e[i].IsScalar() || !YAML::convert<double>::decode(e[i], xyz[i]) || !std::isfinite(xyz[i])) {
          s.fail("targets", "a list of [x, y, z] (m)");
        }
      }
      t->targets.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    if (!s.has("attitudes_deg")) t->attitudes_rad.clear();
  }
  if (s.has("attitudes_deg")) {
    const std::vector<double> deg = s.numbers("attitudes_deg", 0, 1000);
    t->attitudes_rad.clear();
    for (double d : deg) t->attitudes_rad.push_back(d * kPi / 180.0);
    if (!t->attitudes_rad.empty() && t->attitudes_rad.size() != t->targets.size()) {
      s.fail("attitudes_deg", "one attitude per target (" + std::to_string(t->targets.size()) + ")");
    }
  }
  s.vector3("square_center", &t->square_center);
  s.number("square_side", &t->square_side, 1e-4, 10.0);
  s.number("success_tolerance", &t->success_tolerance, 1e-6, 10.0);
  s.number("penetration_fraction", &t->penetration_fraction, 1e-6, 10.0);
  s.number("reference_point_offset", &t->reference_point_offset, 1e-4, 1.0);
  read_peg(s.section("peg"), &t->peg);
  read_book(s.section("book"), &t->book);
  read_hanger(s.section("hanger"), &t->hanger);
  s.reject_unknown_keys();
}

}  // namespace

bool parse_task_kind(const std::string& name, TaskKind* kind) {
  if (name == "peg") *kind = TaskKind::kPeg;
  else if (name == "book") *kind = TaskKind::kBook;
  else if (name == "hanger") *kind = TaskKind::kHanger;
  else return false;
  return true;
}

SceneConfig parse_scene_config(const YAML::Node& document, const std::string& source) {
  if (!document.IsMap()) throw ConfigError(source + ": expected a YAML map at the top level");
  SceneConfig scene;
  Section root(document, source, "");
  read_plant(root.section("plant"), &scene.plant);
  read_task(root.section("task"), &scene.task);
  return scene;
}

SceneConfig load_scene_config(const std::string& path) {
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the config file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": not valid YAML: " + e.what());
  }
  return parse_scene_config(doc, path);
}

}  // namespace gpsplace::sim
