#pragma once
// Plain configuration of the plant (arm model, physics, servo, contacts, camera) and of the task
// (which task, its geometry, start pose and conditions). Every field has a documented default;
// make_default_task_config(kind) fills the per-task defaults. YAML: sim/config_yaml.hpp.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/chain_model.hpp"

namespace gpsplace::sim {

enum class StepMethod {
  kQuickStep,  // dWorldQuickStep: iterative (PGS) solver, fast; iterations below
  kWorldStep,  // dWorldStep: exact (Dantzig) LCP, slower, no constraint reordering
};

struct ServoConfig {
  // Velocity-motor position servo, per joint: commanded joint rate
  //   v = clamp(gain · (q_cmd − q), ±velocity_limit),  motor force limit = effort_limit.
  // gain 30 1/s: a step is first order with time constant 33 ms, so 95 % (1 − e^-3) of an
  // increment is reached within one 0.1 s control period; the discrete loop (1 − gain·dt) stays
  // far from the stability bound gain·dt < 2 at 1 kHz.
  double gain = 30.0;  // 1/s
};

struct ContactConfig {
  // Contact surface layer (m): penetration ODE allows before correcting. <= 0 means
  // 0.1 × the task's smallest clearance (DESIGN.md §9: 0.1–0.25 × clearance).
  double surface_layer = 0.0;
  double max_correcting_vel = 0.1;  // m/s, dWorldSetContactMaxCorrectingVel
  double soft_cfm = 1e-7;           // contact constraint force mixing (stiff: 1e-8..1e-6)
  double soft_erp = 0.2;            // contact error reduction per step
  double friction = 0.4;            // Coulomb coefficient (friction pyramid, dContactApprox1)
  int max_contacts_per_pair = 8;
};

struct CameraConfig {
  int width = 200, height = 200;  // pixels
  // Pinhole intrinsics (pixels): u = fx·x/z + cx, v = fy·y/z + cy in the camera frame
  // (x right, y down, z forward); pixel (i, j) samples at (i + 0.5, j + 0.5).
  double fx = 260.0, fy = 260.0, cx = 100.0, cy = 100.0;
  // Pose: camera at `position` looking at `look_at`, `up` roughly up in the image. When
  // position/look_at are not given, the plant looks at the centroid of the task's targets from
  // `default_offset` (base frame, m).
  std::optional<Eigen::Vector3d> position, look_at;
  Eigen::Vector3d up = Eigen::Vector3d(0.0, 0.0, 1.0);
  Eigen::Vector3d default_offset = Eigen::Vector3d(-0.75, -0.55, 0.45);
  double near_clip = 0.05;  // m
  // Samples per pixel along each axis: 1 samples each pixel at its centre (an edge jumps a whole
  // pixel at once); s > 1 averages s × s samples, so the image of an object moving by a fraction
  // of a pixel changes by a fraction too, as a real sensor's pixel integrates light over its area.
  int supersampling = 1;
};

struct PlantConfig {
  std::string urdf_path = GPSPLACE_SIM_MODELS_DIR "/ur10.urdf";
  std::string base_link = "base_link";
  std::string tip_link = "tool0";   // the flange; the object is held in this frame
  ModelOptions model_options;
  double physics_dt = 0.001;        // s (1 kHz)
  double control_period = 0.1;      // s per step() call; a multiple of physics_dt
  int horizon = 20;                 // T, control steps per episode
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  // m/s², base frame
  // dWorldStep by default: for this small system (6 hinges + motors + a few contacts, ~60
  // constraint rows) the exact LCP is both faster and far more accurate than QuickStep with 60
  // iterations (measured on the peg scene: gravity sag 2e-9 vs 2.5e-4 rad, contact depth 0.1
  // vs 0.6 mm when pressing at the effort limits, 13–21 vs 55–65 µs per step in contact).
  StepMethod step_method = StepMethod::kWorldStep;
  int quickstep_iterations = 60;    // >= 50 for tight clearances (DESIGN.md §9)
  double world_cfm = 1e-9;          // joint constraint softness (stiff hinges and motors)
  double world_erp = 0.2;
  bool self_collision = false;      // non-adjacent arm links; adjacent links never collide
  ServoConfig servo;
  ContactConfig contact;
  CameraConfig camera;
};

enum class TaskKind { kPeg, kBook, kHanger };

const char* task_name(TaskKind kind);

// Peg: a solid cylinder held coaxially below the flange, inserted into a square hole (built
// from four wall boxes and a floor) in a block standing on a table.
struct PegGeometry {
  double radius = 0.02;         // m (enlarged like the paper's CNN scene so it is visible)
  double length = 0.12;         // m
  double grasp_offset = 0.0;    // m between the flange and the top of the peg
  double clearance = 0.003;     // m per side between peg and hole wall
  double depth = 0.05;          // m of the hole
  double block_size = 0.16;     // m outer edge of the block (square)
  double floor_thickness = 0.02;
  double mass = 0.2;            // kg
};

// Book: a box held at its top edge; placed upright into a slot between two partitions on a
// shelf board. The slot's width axis is the book's thickness axis (object x).
struct BookGeometry {
  double thickness = 0.04, length = 0.16, height = 0.22;  // m (object x, y, z)
  double grasp_offset = 0.0;           // m between the flange and the top of the book
  double clearance = 0.01;             // m per side in the slot
  double partition_thickness = 0.02, partition_length = 0.24, partition_height = 0.12;  // m
  double board_size = 0.40, board_thickness = 0.02;  // m
  double mass = 0.5;                   // kg
};

// Hanger: a planar hanger (object x–z plane) whose inverted-U hook straddles a horizontal rail
// along object y; the hook's inner top rests on the rail. Held by the flange above the hook.
struct HangerGeometry {
  double rail_radius = 0.012;     // m
  double rail_length = 0.50;      // m
  double clearance = 0.006;       // m per side between rail and the hook's prongs
  double wire = 0.012;            // m, square cross-section of the hook/hanger bars
  double hook_depth = 0.03;       // m the short (back) prong reaches below the rail top
  double stem_length = 0.07;      // m the front prong/stem reaches below the rail top
  double shoulder_width = 0.25;   // m of the shoulder bar (from the stem outwards)
  double grasp_offset = 0.0;      // m between flange and the hook's top
  double mass = 0.15;             // kg
};

enum class TargetLayout {
  kList,       // `targets` (and `attitudes_deg`) as given
  kCnnSquare,  // 4 vertices of a square of side square_side centred at square_center (z fixed)
};

struct TaskConfig {
  TaskKind kind = TaskKind::kPeg;
  std::vector<double> start_q;                 // rad, one per joint
  TargetLayout layout = TargetLayout::kList;
  std::vector<Eigen::Vector3d> targets;        // base frame (m): where the object's anchor goes
  std::vector<double> attitudes_rad;           // about base z, relative to the start attitude;
                                               // empty = all 0, else one per target
  Eigen::Vector3d square_center = Eigen::Vector3d(-0.70, -0.16, 0.17);
  double square_side = 0.20;                   // m
  double success_tolerance = 0.01;             // m, mean distance of the 3 points
  double penetration_fraction = 0.2;           // allowed penetration = fraction × clearance
  double reference_point_offset = 0.05;        // m, see Task::reference_points
  PegGeometry peg;
  BookGeometry book;
  HangerGeometry hanger;
};

// Defaults for one task: start pose, conditions, tolerance. The start pose (UR10 rad)
// q = [0, −1.49, 1.84, −1.9208, −π/2, 0] puts the flange at ≈ (−0.703, −0.164, 0.449) m pointing
// straight down; all default targets are a short (≤ 0.25 m) motion below it.
TaskConfig make_default_task_config(TaskKind kind);

}  // namespace gpsplace::sim
