#include "sim/ode_world.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include <ode/ode.h>

#include "sim/kinematics.hpp"
#include "sim/math_constants.hpp"

namespace gpsplace::sim {
// What an ODE geom belongs to, read back through dGeomGetData in the contact callback. Not in
// the anonymous namespace: ArmWorld::Impl stores the tags.
enum class OdeGeomKind { kArm, kObject, kFixture, kFloor };

struct OdeGeomTag {
  OdeGeomKind kind;
  int segment;  // arm: segment index (0 = static base)
};

namespace {

std::mutex& ode_step_mutex() {
  static std::mutex m;
  return m;
}

void ensure_ode_initialised() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

void to_ode(const Eigen::Matrix3d& r, dMatrix3 out) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[4 * i + j] = r(i, j);
    out[4 * i + 3] = 0.0;
  }
}

Eigen::Matrix3d from_ode(const dReal* r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r[4 * i + j];
  return m;
}

dGeomID create_geom(dSpaceID space, const Shape& s) {
  switch (s.type) {
    case ShapeType::kBox: return dCreateBox(space, s.size.x(), s.size.y(), s.size.z());
    case ShapeType::kCylinder: return dCreateCylinder(space, s.size.x(), s.size.z());
    case ShapeType::kSphere: return dCreateSphere(space, s.size.x());
  }
  return nullptr;
}

// ODE's hinge angle lives in (−π, π]; the wrapped difference of two readings one physics step
// apart is the true increment as long as a joint turns less than π per step.
double wrap(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

}  // namespace

struct ArmWorld::Impl {
  PlantConfig cfg;
  const ChainModel* model = nullptr;
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contacts = nullptr;
  unsigned long rng_seed = 0;  // this world's dRand state, swapped in around QuickStep
  // This world's own (single-threaded) step threading object: worlds that used ODE's shared
  // default one could not step on two threads at once.
  dThreadingImplementationID threading = nullptr;
  std::vector<dBodyID> bodies;      // index s-1 for segment s
  std::vector<dJointID> hinges;
  std::vector<Eigen::Vector3d> coms;  // segment frame -> body frame offsets (body at the com)
  std::vector<OdeGeomTag> tags;       // stable storage for dGeomSetData
  std::vector<dContact> buffer;
  std::vector<double> velocity_limit;
  int object_contacts = 0;
  double max_depth_step = 0.0;

  static void near_callback(void* data, dGeomID a, dGeomID b) {
    static_cast<Impl*>(data)->collide(a, b);
  }

  void collide(dGeomID a, dGeomID b) {
    const OdeGeomTag& ta = *static_cast<const OdeGeomTag*>(dGeomGetData(a));
    const OdeGeomTag& tb = *static_cast<const OdeGeomTag*>(dGeomGetData(b));
    const dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (ba == nullptr && bb == nullptr) return;  // static against static
    const bool arm_a = ta.kind == OdeGeomKind::kArm, arm_b = tb.kind == OdeGeomKind::kArm;
    if (arm_a && arm_b) {
      if (!cfg.self_collision || std::abs(ta.segment - tb.segment) <= 1) return;
    }
    const bool obj_a = ta.kind == OdeGeomKind::kObject, obj_b = tb.kind == OdeGeomKind::kObject;
    if ((obj_a && arm_b) || (obj_b && arm_a)) return;  // the object is held by the arm
    const int n = dCollide(a, b, static_cast<int>(buffer.size()), &buffer[0].geom,
                           sizeof(dContact));
    if (n <= 0) return;
    const bool object_fixture = (obj_a && tb.kind == OdeGeomKind::kFixture) ||
                                (obj_b && ta.kind == OdeGeomKind::kFixture);
    for (int i = 0; i < n; ++i) {
      dContact& c = buffer[static_cast<size_t>(i)];
      c.surface.mode = dContactApprox1 | dContactSoftCFM | dContactSoftERP;
      c.surface.mu = cfg.contact.friction;
      c.surface.soft_cfm = cfg.contact.soft_cfm;
      c.surface.soft_erp = cfg.contact.soft_erp;
      dJointID j = dJointCreateContact(world, contacts, &c);
      dJointAttach(j, ba, bb);
      if (object_fixture) {
        ++object_contacts;
        max_depth_step = std::max(max_depth_step, static_cast<double>(c.geom.depth));
      }
    }
  }

  void add_geom(const Shape& s, OdeGeomKind kind, int segment, dBodyID body,
                const Eigen::Vector3d& body_com) {
    dGeomID g = create_geom(space, s);
    tags.push_back(OdeGeomTag{kind, segment});
    dGeomSetData(g, &tags.back());
    dMatrix3 r;
    to_ode(s.pose.linear(), r);
    if (body == nullptr) {
      const Eigen::Vector3d p = s.pose.translation();
      dGeomSetPosition(g, p.x(), p.y(), p.z());
      dGeomSetRotation(g, r);
    } else {
      dGeomSetBody(g, body);
      const Eigen::Vector3d p = s.pose.translation() - body_com;  // body frame = segment at com
      dGeomSetOffsetPosition(g, p.x(), p.y(), p.z());
      dGeomSetOffsetRotation(g, r);
    }
  }

  ~Impl() {
    if (contacts) dJointGroupDestroy(contacts);
    if (space) dSpaceDestroy(space);  // destroys its geoms (cleanup mode on)
    if (world) dWorldDestroy(world);  // destroys bodies and joints
    if (threading) dThreadingFreeImplementation(threading);
  }
};

ArmWorld::ArmWorld(const PlantConfig& config, const WorldSpec& spec, uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  ensure_ode_initialised();
  Impl& w = *impl_;
  w.rng_seed = static_cast<unsigned long>(seed);
  w.cfg = config;
  w.model = spec.model;
  const ChainModel& model = *spec.model;
  const int n = model.dofs();

  w.world = dWorldCreate();
  w.threading = dThreadingAllocateSelfThreadedImplementation();
  if (w.world && w.threading) {
    dWorldSetStepThreadingImplementation(w.world, dThreadingImplementationGetFunctions(w.threading),
                                         w.threading);
  }
  w.space = dSimpleSpaceCreate(nullptr);  // all-pairs in creation order: deterministic
  w.contacts = dJointGroupCreate(0);
  if (!w.world || !w.space || !w.contacts) throw std::runtime_error("ODE: cannot create world");
  dWorldSetGravity(w.world, config.gravity.x(), config.gravity.y(), config.gravity.z());
  dWorldSetERP(w.world, config.world_erp);
  dWorldSetCFM(w.world, config.world_cfm);
  dWorldSetContactSurfaceLayer(w.world, spec.surface_layer);
  dWorldSetContactMaxCorrectingVel(w.world, config.contact.max_correcting_vel);
  dWorldSetQuickStepNumIterations(w.world, config.quickstep_iterations);
  dWorldSetAutoDisableFlag(w.world, 0);
  w.buffer.resize(static_cast<size_t>(std::max(1, config.contact.max_contacts_per_pair)));

  // Geom tags are referenced by pointer: reserve so push_back never reallocates.
  size_t geom_count = spec.fixture.size() + spec.object.size() + 1;
  for (const auto& shapes : model.shapes) geom_count += shapes.size();
  w.tags.reserve(geom_count);

  const std::vector<Eigen::Isometry3d> poses = segment_poses(model, spec.q_start);
  w.coms.assign(static_cast<size_t>(n) + 1, Eigen::Vector3d::Zero());
  for (int s = 1; s <= n; ++s) {
    SegmentInertial in = model.inertials[static_cast<size_t>(s)];
    if (s == n) in = combine_inertials(in, spec.object_inertial);
    w.coms[static_cast<size_t>(s)] = in.com;
    dBodyID body = dBodyCreate(w.world);
    const Eigen::Vector3d p = poses[static_cast<size_t>(s)] * in.com;
    dBodySetPosition(body, p.x(), p.y(), p.z());
    dMatrix3 r;
    to_ode(poses[static_cast<size_t>(s)].linear(), r);
    dBodySetRotation(body, r);
    dMass m;
    dMassSetParameters(&m, in.mass, 0, 0, 0, in.inertia(0, 0), in.inertia(1, 1), in.inertia(2, 2),
                       in.inertia(0, 1), in.inertia(0, 2), in.inertia(1, 2));
    dBodySetMass(body, &m);
    w.bodies.push_back(body);
  }
  // Hinges: body of segment j+1 relative to segment j (the world for j = 0), so that the hinge
  // angle and the motor rate have the URDF joint's sign.
  for (int j = 0; j < n; ++j) {
    const ChainJoint& joint = model.joints[static_cast<size_t>(j)];
    const Eigen::Isometry3d frame = poses[static_cast<size_t>(j)] * joint.origin;
    const Eigen::Vector3d anchor = frame.translation(), axis = frame.linear() * joint.axis;
    dJointID h = dJointCreateHinge(w.world, nullptr);
    dJointAttach(h, w.bodies[static_cast<size_t>(j)], j == 0 ? nullptr : w.bodies[static_cast<size_t>(j) - 1]);
    dJointSetHingeAnchor(h, anchor.x(), anchor.y(), anchor.z());
    dJointSetHingeAxis(h, axis.x(), axis.y(), axis.z());
    dJointSetHingeParam(h, dParamFMax, joint.effort_limit);
    dJointSetHingeParam(h, dParamVel, 0.0);
    // ODE's stops act on the hinge angle, measured from the build pose in (−π, π]; they are only
    // meaningful when both limits are within that range. Wider limits (the UR10's ±2π) are
    // enforced by clamping the servo command instead.
    const double lo = joint.lower - spec.q_start[j], hi = joint.upper - spec.q_start[j];
    if (std::isfinite(lo) && std::isfinite(hi) && lo > -kPi + 0.05 && hi < kPi - 0.05) {
      dJointSetHingeParam(h, dParamLoStop, lo);
      dJointSetHingeParam(h, dParamHiStop, hi);
    }
    w.hinges.push_back(h);
    w.velocity_limit.push_back(joint.velocity_limit);
  }
  for (int s = 0; s <= n; ++s) {
    dBodyID body = s == 0 ? nullptr : w.bodies[static_cast<size_t>(s) - 1];
    for (const SegmentShape& ss : model.shapes[static_cast<size_t>(s)]) {
      w.add_geom(ss.shape, OdeGeomKind::kArm, s, body, w.coms[static_cast<size_t>(s)]);
    }
  }
  for (const Shape& s : spec.object) {
    w.add_geom(s, OdeGeomKind::kObject, n, w.bodies.back(), w.coms[static_cast<size_t>(n)]);
  }
  for (const Shape& s : spec.fixture) w.add_geom(s, OdeGeomKind::kFixture, -1, nullptr, Eigen::Vector3d::Zero());
  dGeomID floor = dCreatePlane(w.space, 0, 0, 1, 0);
  w.tags.push_back(OdeGeomTag{OdeGeomKind::kFloor, -1});
  dGeomSetData(floor, &w.tags.back());

  q_start_ = spec.q_start;
  q_ = spec.q_start;
  raw_prev_ = Eigen::VectorXd::Zero(n);
  unwrapped_ = Eigen::VectorXd::Zero(n);
}

ArmWorld::~ArmWorld() = default;

void ArmWorld::step(const Eigen::VectorXd& q_cmd) {
  Impl& w = *impl_;
  const int n = static_cast<int>(w.hinges.size());
  for (int j = 0; j < n; ++j) {
    const double vmax = w.velocity_limit[static_cast<size_t>(j)];
    const double v = std::clamp(w.cfg.servo.gain * (q_cmd[j] - q_[j]), -vmax, vmax);
    dJointSetHingeParam(w.hinges[static_cast<size_t>(j)], dParamVel, v);
  }
  w.object_contacts = 0;
  w.max_depth_step = 0.0;
  dSpaceCollide(w.space, &w, &Impl::near_callback);
  if (w.cfg.step_method == StepMethod::kQuickStep) {
    // QuickStep reorders constraints with ODE's process-wide dRand generator: step under one
    // lock with this world's own generator state swapped in, so every world stays
    // deterministic whatever other threads do. dWorldStep draws no random numbers.
    std::lock_guard<std::mutex> lock(ode_step_mutex());
    dRandSetSeed(w.rng_seed);
    dWorldQuickStep(w.world, w.cfg.physics_dt);
    w.rng_seed = dRandGetSeed();
  } else {
    dWorldStep(w.world, w.cfg.physics_dt);
  }
  dJointGroupEmpty(w.contacts);
  for (int j = 0; j < n; ++j) {
    const double raw = dJointGetHingeAngle(w.hinges[static_cast<size_t>(j)]);
    unwrapped_[j] += wrap(raw - raw_prev_[j]);
    raw_prev_[j] = raw;
  }
  q_ = q_start_ + unwrapped_;
  object_contacts_ = w.object_contacts;
  max_object_depth_ = std::max(max_object_depth_, w.max_depth_step);
  ++steps_;
}

Eigen::VectorXd ArmWorld::qd() const {
  const Impl& w = *impl_;
  Eigen::VectorXd v(static_cast<Eigen::Index>(w.hinges.size()));
  for (size_t j = 0; j < w.hinges.size(); ++j) v[static_cast<Eigen::Index>(j)] = dJointGetHingeAngleRate(w.hinges[j]);
  return v;
}

Eigen::Isometry3d ArmWorld::segment_pose(int segment) const {
  if (segment == 0) return Eigen::Isometry3d::Identity();
  const Impl& w = *impl_;
  dBodyID b = w.bodies[static_cast<size_t>(segment) - 1];
  const dReal* p = dBodyGetPosition(b);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = from_ode(dBodyGetRotation(b));
  t.translation() = Eigen::Vector3d(p[0], p[1], p[2]) - t.linear() * w.coms[static_cast<size_t>(segment)];
  return t;
}

Eigen::Vector3d ArmWorld::point_velocity(int segment, const Eigen::Vector3d& base_point) const {
  if (segment == 0) return Eigen::Vector3d::Zero();
  dVector3 v;
  dBodyGetPointVel(impl_->bodies[static_cast<size_t>(segment) - 1], base_point.x(), base_point.y(),
                   base_point.z(), v);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Vector3d ArmWorld::angular_velocity(int segment) const {
  if (segment == 0) return Eigen::Vector3d::Zero();
  const dReal* w = dBodyGetAngularVel(impl_->bodies[static_cast<size_t>(segment) - 1]);
  return Eigen::Vector3d(w[0], w[1], w[2]);
}

}  // namespace gpsplace::sim
