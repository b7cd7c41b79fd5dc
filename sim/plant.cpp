#include "sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/errors.hpp"
#include "sim/kinematics.hpp"
#include "sim/math_constants.hpp"
#include "sim/ode_world.hpp"
#include "sim/penetration.hpp"
#include "sim/renderer.hpp"

namespace gpsplace::sim {
namespace {

double wrap_angle(double a) {
  a = std::fmod(a, 2.0 * kPi);
  if (a > kPi) a -= 2.0 * kPi;
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

double shape_volume(const Shape& s) {
  switch (s.type) {
    case ShapeType::kBox: return s.size.x() * s.size.y() * s.size.z();
    case ShapeType::kCylinder: return kPi * s.size.x() * s.size.x() * s.size.z();
    case ShapeType::kSphere: return 4.0 / 3.0 * kPi * std::pow(s.size.x(), 3);
  }
  return 0.0;
}

// Inertial of a solid primitive of mass m about its centre, in its own axes.
Eigen::Matrix3d solid_inertia(const Shape& s, double m) {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  switch (s.type) {
    case ShapeType::kBox: {
      const Eigen::Vector3d e = s.size.cwiseProduct(s.size);
      d = Eigen::Vector3d(e.y() + e.z(), e.x() + e.z(), e.x() + e.y()) * (m / 12.0);
      break;
    }
    case ShapeType::kCylinder: {
      const double r2 = s.size.x() * s.size.x(), l2 = s.size.z() * s.size.z();
      const double t = m * (3.0 * r2 + l2) / 12.0;
      d = Eigen::Vector3d(t, t, 0.5 * m * r2);
      break;
    }
    case ShapeType::kSphere: {
      const double t = 0.4 * m * s.size.x() * s.size.x();
      d = Eigen::Vector3d(t, t, t);
      break;
    }
  }
  return d.asDiagonal();
}

// The held object's inertial in frame `frame_from_object`: its mass spread over its parts in
// proportion to their volumes, each a uniform solid.
SegmentInertial object_inertial(const std::vector<ColouredShape>& parts, double mass,
                                const Eigen::Isometry3d& frame_from_object) {
  double volume = 0.0;
  for (const ColouredShape& p : parts) volume += shape_volume(p.shape);
  SegmentInertial total;
  for (const ColouredShape& p : parts) {
    const double m = mass * shape_volume(p.shape) / volume;
    const Eigen::Isometry3d pose = frame_from_object * p.shape.pose;
    SegmentInertial part;
    part.mass = m;
    part.com = pose.translation();
    part.inertia = pose.linear() * solid_inertia(p.shape, m) * pose.linear().transpose();
    total = combine_inertials(total, part);
  }
  return total;
}

void check(bool ok, const std::string& key, const std::string& what) {
  if (!ok) throw ConfigError("plant config: '" + key + "' " + what);
}

}  // namespace

struct Plant::State {
  PlantConfig pc;
  ChainModel model;
  std::unique_ptr<Task> task;
  std::vector<Condition> conditions;
  Eigen::VectorXd q_start, lower, upper;
  Eigen::Isometry3d segment_from_flange = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d flange_from_object = Eigen::Isometry3d::Identity();
  std::vector<ColouredShape> object_parts;          // O frame
  std::vector<Eigen::Vector3d> points_object, points_flange, object_samples;
  SegmentInertial object_inertial_in_segment;
  double yaw_ref = 0.0, surface_layer = 0.0;
  int substeps = 1;
  int tip_link = 0;  // index of PlantConfig::tip_link (the flange) in model.links
  Camera camera;

  // Per episode.
  Condition current;
  Eigen::Isometry3d target_frame = Eigen::Isometry3d::Identity();
  std::vector<ColouredShape> fixture_base;  // base frame
  std::unique_ptr<ArmWorld> world;
  int steps_done = 0;
  double max_geometric_penetration = 0.0;

  int n() const { return model.dofs(); }

  Eigen::Isometry3d flange_pose() const {
    return world->segment_pose(n()) * segment_from_flange;
  }
  Eigen::Isometry3d object_pose() const { return flange_pose() * flange_from_object; }

  // The camera image of this episode's scene with the arm's segments at `poses` (base <-
  // segment, s = 0..n): the physics state's (render) or forward kinematics' (render_at).
  void render_with_segments(const std::vector<Eigen::Isometry3d>& poses, Image* out) const {
    std::vector<ColouredShape> scene;
    Eigen::Isometry3d floor = Eigen::Isometry3d::Identity();
    floor.translation() = Eigen::Vector3d(0.0, 0.0, -0.005);
    scene.push_back({make_box(Eigen::Vector3d(4.0, 4.0, 0.01), floor), Colour{0.30, 0.33, 0.30}});
    scene.insert(scene.end(), fixture_base.begin(), fixture_base.end());
    const Colour arm{0.75, 0.78, 0.82}, joint_colour{0.25, 0.35, 0.55};
    for (int seg = 0; seg <= n(); ++seg) {
      const Eigen::Isometry3d& pose = poses[static_cast<size_t>(seg)];
      for (const SegmentShape& ss : model.shapes[static_cast<size_t>(seg)]) {
        Shape shape = ss.shape;
        shape.pose = pose * shape.pose;
        scene.push_back({shape, seg % 2 == 0 ? joint_colour : arm});
      }
    }
    const Eigen::Isometry3d object = poses[static_cast<size_t>(n())] * segment_from_flange * flange_from_object;
    for (const ColouredShape& p : object_parts) {
      ColouredShape c = p;
      c.shape.pose = object * c.shape.pose;
      scene.push_back(c);
    }
    render_scene(camera, scene, out);
  }

  void update_geometric_penetration() {
    const Eigen::Isometry3d pose = object_pose();
    for (const Eigen::Vector3d& p_object : object_samples) {
      const Eigen::Vector3d p = pose * p_object;
      for (const ColouredShape& f : fixture_base) {
        max_geometric_penetration = std::max(max_geometric_penetration, point_penetration(f.shape, p));
      }
    }
  }

  void start_episode(const Condition& c, uint64_t seed) {
    current = c;
    target_frame = Eigen::Isometry3d::Identity();
    target_frame.translation() = c.target;
    target_frame.rotate(Eigen::AngleAxisd(yaw_ref + c.attitude_rad, Eigen::Vector3d::UnitZ()));
    fixture_base = task->fixture(c);
    WorldSpec spec;
    spec.model = &model;
    spec.q_start = q_start;
    for (ColouredShape& f : fixture_base) {
      f.shape.pose = target_frame * f.shape.pose;
      spec.fixture.push_back(f.shape);
    }
    const Eigen::Isometry3d segment_from_object = segment_from_flange * flange_from_object;
    for (const ColouredShape& p : object_parts) {
      Shape s = p.shape;
      s.pose = segment_from_object * s.pose;
      spec.object.push_back(s);
    }
    spec.object_inertial = object_inertial_in_segment;
    spec.surface_layer = surface_layer;
    world.reset();  // destroy the old world before creating the new one
    world = std::make_unique<ArmWorld>(pc, spec, seed);
    steps_done = 0;
    max_geometric_penetration = 0.0;
    update_geometric_penetration();
  }
};

Plant::Plant(const PlantConfig& pc, const TaskConfig& tc) : s_(std::make_unique<State>()) {
  State& s = *s_;
  s.pc = pc;
  check(pc.physics_dt > 0.0 && pc.physics_dt <= 0.01, "physics_dt", "must be in (0, 0.01] s");
  check(pc.control_period >= pc.physics_dt, "control_period", "must be >= physics_dt");
  const double ratio = pc.control_period / pc.physics_dt;
  check(std::abs(ratio - std::round(ratio)) < 1e-6 * ratio, "control_period",
        "must be a whole multiple of physics_dt");
  s.substeps = static_cast<int>(std::lround(ratio));
  check(pc.horizon > 0, "horizon", "must be > 0");
  check(pc.servo.gain > 0.0 && pc.servo.gain * pc.physics_dt < 1.0, "servo.gain",
        "must be > 0 and below 1/physics_dt (discrete servo stability)");
  check(pc.quickstep_iterations >= 1, "quickstep_iterations", "must be >= 1");
  check(pc.world_cfm >= 0.0 && pc.world_erp > 0.0 && pc.world_erp <= 1.0, "world_cfm/world_erp",
        "must be cfm >= 0 and erp in (0, 1]");
  check(pc.contact.max_correcting_vel > 0.0, "contact.max_correcting_vel", "must be > 0");
  check(pc.contact.soft_cfm >= 0.0 && pc.contact.soft_erp > 0.0 && pc.contact.soft_erp <= 1.0,
        "contact.soft_cfm/soft_erp", "must be cfm >= 0 and erp in (0, 1]");
  check(pc.contact.friction >= 0.0, "contact.friction", "must be >= 0");
  check(pc.contact.max_contacts_per_pair >= 1 && pc.contact.max_contacts_per_pair <= 64,
        "contact.max_contacts_per_pair", "must be in [1, 64]");
  const CameraConfig& cam = pc.camera;
  check(cam.width > 0 && cam.height > 0 && cam.width <= 4096 && cam.height <= 4096, "camera.width/height",
        "must be in [1, 4096]");
  check(cam.fx > 0.0 && cam.fy > 0.0 && cam.near_clip > 0.0, "camera.fx/fy/near_clip", "must be > 0");
  check(cam.supersampling >= 1 && cam.supersampling <= 8 && cam.width * cam.supersampling <= 8192 &&
            cam.height * cam.supersampling <= 8192,
        "camera.supersampling", "must be in [1, 8], with width and height times it at most 8192");

  s.model = load_chain_model_file(pc.urdf_path, pc.base_link, pc.tip_link, pc.model_options);
  s.task = make_task(tc);
  s.conditions = s.task->conditions();
  const int n = s.n();
  if (n == 0) {
    throw ModelError(pc.urdf_path + ": link '" + pc.tip_link + "': no movable joint between '" +
                     pc.base_link + "' and it");
  }
  const std::string task_key = std::string("task '") + task_name(tc.kind) + "'";
  if (static_cast<int>(tc.start_q.size()) != n) {
    throw ConfigError(task_key + ": start_q has " + std::to_string(tc.start_q.size()) +
                      " entries, the arm has " + std::to_string(n) + " joints");
  }
  s.q_start = Eigen::Map<const Eigen::VectorXd>(tc.start_q.data(), n);
  s.lower.resize(n);
  s.upper.resize(n);
  for (int j = 0; j < n; ++j) {
    const ChainJoint& joint = s.model.joints[static_cast<size_t>(j)];
    s.lower[j] = joint.lower;
    s.upper[j] = joint.upper;
    if (!(s.q_start[j] >= joint.lower && s.q_start[j] <= joint.upper)) {
      throw ConfigError(task_key + ": start_q[" + std::to_string(j) + "] is outside the limits of '" +
                        joint.name + "'");
    }
  }
  const int tip = find_link(s.model, pc.tip_link);
  s.tip_link = tip;
  s.segment_from_flange = s.model.links[static_cast<size_t>(tip)].in_segment;
  s.flange_from_object = s.task->flange_from_object();
  s.object_parts = s.task->object_parts();
  s.points_object = s.task->reference_points();
  for (const Eigen::Vector3d& p : s.points_object) s.points_flange.push_back(s.flange_from_object * p);
  for (const ColouredShape& part : s.object_parts) {
    for (const Eigen::Vector3d& p : surface_samples(part.shape)) s.object_samples.push_back(p);
  }
  s.object_inertial_in_segment = object_inertial(s.object_parts, s.task->object_mass(),
                                                 s.segment_from_flange * s.flange_from_object);
  s.surface_layer = pc.contact.surface_layer > 0.0 ? pc.contact.surface_layer
                                                   : 0.1 * s.task->clearance();
  // yaw_ref: heading of the object's x axis at the start pose.
  const Eigen::Isometry3d start_object =
      link_pose(s.model, s.q_start, tip) * s.flange_from_object;
  const Eigen::Vector3d x_axis = start_object.linear().col(0);
  s.yaw_ref = std::atan2(x_axis.y(), x_axis.x());

  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Condition& c : s.conditions) centroid += c.target;
  centroid /= static_cast<double>(s.conditions.size());
  s.camera = make_camera(cam, centroid + Eigen::Vector3d(0.0, 0.0, 0.05));
  s.start_episode(s.conditions.front(), 0);
}

Plant::~Plant() = default;
Plant::Plant(Plant&&) noexcept = default;
Plant& Plant::operator=(Plant&&) noexcept = default;

int Plant::num_conditions() const { return static_cast<int>(s_->conditions.size()); }

Condition Plant::condition(int index) const {
  if (index < 0 || index >= num_conditions()) throw std::out_of_range("Plant: condition index out of range");
  return s_->conditions[static_cast<size_t>(index)];
}

void Plant::reset(int condition_index, uint64_t seed) {
  s_->start_episode(condition(condition_index), seed);
}

void Plant::reset_to_target(const Eigen::Vector3d& target, double attitude_rad, uint64_t seed) {
  if (!target.allFinite() || !std::isfinite(attitude_rad)) {
    throw std::invalid_argument("Plant::reset_to_target: target and attitude must be finite");
  }
  s_->start_episode(Condition{target, attitude_rad}, seed);
}

void Plant::step(const Eigen::VectorXd& q_cmd) {
  State& s = *s_;
  if (q_cmd.size() != s.n() || !q_cmd.allFinite()) {
    throw std::invalid_argument("Plant::step: q_cmd must have " + std::to_string(s.n()) +
                                " finite entries");
  }
  const Eigen::VectorXd target = q_cmd.cwiseMax(s.lower).cwiseMin(s.upper);
  for (int i = 0; i < s.substeps; ++i) s.world->step(target);
  ++s.steps_done;
  s.update_geometric_penetration();
}

Observation Plant::observe() const {
  const State& s = *s_;
  Observation o;
  o.q = s.world->q();
  o.qd = s.world->qd();
  const Eigen::Isometry3d flange = s.flange_pose();
  o.flange_pos = flange.translation();
  o.flange_rot = flange.linear();
  o.flange_lin_vel = s.world->point_velocity(s.n(), o.flange_pos);
  o.flange_ang_vel = s.world->angular_velocity(s.n());
  for (const Eigen::Vector3d& p : s.points_flange) {
    const Eigen::Vector3d x = flange * p;
    o.points.push_back(x);
    o.point_vels.push_back(s.world->point_velocity(s.n(), x));
  }
  return o;
}

Observation Plant::observe_at(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
  const State& s = *s_;
  if (q.size() != s.n() || qd.size() != s.n() || !q.allFinite() || !qd.allFinite()) {
    throw std::invalid_argument("Plant::observe_at: q and qd must have " + std::to_string(s.n()) +
                                " finite entries");
  }
  Observation o;
  o.q = q;
  o.qd = qd;
  const Eigen::Isometry3d flange = segment_poses(s.model, q)[static_cast<size_t>(s.n())] * s.segment_from_flange;
  o.flange_pos = flange.translation();
  o.flange_rot = flange.linear();
  // The flange origin's velocity J(0) qd and the flange's ω; every other point fixed to the
  // flange moves rigidly with it: v(x) = v + ω × (x − p).
  o.flange_lin_vel = point_jacobian(s.model, q, s.tip_link, Eigen::Vector3d::Zero()) * qd;
  o.flange_ang_vel = segment_angular_velocity(s.model, q, qd, s.n());
  for (const Eigen::Vector3d& p : s.points_flange) {
    const Eigen::Vector3d x = flange * p;
    o.points.push_back(x);
    o.point_vels.push_back(o.flange_lin_vel + o.flange_ang_vel.cross(x - o.flange_pos));
  }
  return o;
}

Metrics Plant::metrics() const {
  const State& s = *s_;
  Metrics m;
  const Eigen::Isometry3d object = s.object_pose();
  double sum = 0.0;
  for (const Eigen::Vector3d& p : s.points_object) {
    const Eigen::Vector3d offset = object * p - s.target_frame * p;
    sum += offset.norm();
    m.placement_offset_m += offset;
  }
  m.placement_error_m = sum / static_cast<double>(s.points_object.size());
  m.placement_offset_m /= static_cast<double>(s.points_object.size());
  if (s.task->reports_attitude()) {
    const Eigen::Vector3d x = object.linear().col(0);
    m.attitude_error_rad = wrap_angle(std::atan2(x.y(), x.x()) - s.yaw_ref - s.current.attitude_rad);
  }
  const double tol = s.task->penetration_tolerance();
  m.max_contact_depth_m = s.world->max_object_contact_depth();
  m.max_geometric_penetration_m = s.max_geometric_penetration;
  m.corridor_ok = s.task->corridor_ok(s.target_frame.inverse() * object, tol);
  m.constraint_ok = m.max_contact_depth_m <= tol && m.max_geometric_penetration_m <= tol && m.corridor_ok;
  m.success = m.placement_error_m < s.task->config().success_tolerance && m.constraint_ok;
  return m;
}

void Plant::render(Image& out) const {
  const State& s = *s_;
  std::vector<Eigen::Isometry3d> poses;
  for (int seg = 0; seg <= s.n(); ++seg) poses.push_back(s.world->segment_pose(seg));
  s.render_with_segments(poses, &out);
}

void Plant::render_at(const Eigen::VectorXd& q, Image& out) const {
  const State& s = *s_;
  if (q.size() != s.n() || !q.allFinite()) {
    throw std::invalid_argument("Plant::render_at: q must have " + std::to_string(s.n()) + " finite entries");
  }
  s.render_with_segments(segment_poses(s.model, q), &out);
}

const std::vector<Eigen::Vector3d>& Plant::object_points_in_flange() const { return s_->points_flange; }

std::vector<Eigen::Vector3d> Plant::target_points() const {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& p : s_->points_object) out.push_back(s_->target_frame * p);
  return out;
}

Eigen::Isometry3d Plant::target_frame() const { return s_->target_frame; }
Eigen::VectorXd Plant::joint_lower() const { return s_->lower; }
Eigen::VectorXd Plant::joint_upper() const { return s_->upper; }

Eigen::VectorXd Plant::velocity_limits() const {
  Eigen::VectorXd v(s_->n());
  for (int j = 0; j < s_->n(); ++j) v[j] = s_->model.joints[static_cast<size_t>(j)].velocity_limit;
  return v;
}

Eigen::VectorXd Plant::effort_limits() const {
  Eigen::VectorXd v(s_->n());
  for (int j = 0; j < s_->n(); ++j) v[j] = s_->model.joints[static_cast<size_t>(j)].effort_limit;
  return v;
}

Eigen::VectorXd Plant::start_pose() const { return s_->q_start; }
double Plant::control_period() const { return s_->pc.control_period; }
double Plant::physics_dt() const { return s_->pc.physics_dt; }
int Plant::horizon() const { return s_->pc.horizon; }
int Plant::dofs() const { return s_->n(); }
double Plant::elapsed_time() const { return s_->steps_done * s_->pc.control_period; }
const ChainModel& Plant::model() const { return s_->model; }
const Task& Plant::task() const { return *s_->task; }
const PlantConfig& Plant::plant_config() const { return s_->pc; }

}  // namespace gpsplace::sim
