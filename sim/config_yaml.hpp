#pragma once
// YAML -> PlantConfig / TaskConfig. The document is a map; this reads its `plant:` and `task:`
// sections (other top-level keys belong to other parts and are left alone). Every key is
// optional and defaults to the struct's documented default; `task.name` (peg|book|hanger)
// selects make_default_task_config(kind) as the base that the other task keys override.
// Unknown keys, wrong types and out-of-range values throw ConfigError naming the file, the
// key path (e.g. plant.contact.friction), the line and what was expected.
//
// plant:   urdf (path, relative to the YAML file's folder), base_link, tip_link,
//          mesh_as_bounding_box, mesh_extents {filename: [x, y, z]}, physics_dt, control_period,
//          horizon, gravity [x, y, z], step_method (world_step|quick_step), quickstep_iterations,
//          world_cfm, world_erp, self_collision,
//          servo {gain}, contact {surface_layer, max_correcting_vel, soft_cfm, soft_erp, friction,
//          max_contacts_per_pair}, camera {width, height, fx, fy, cx, cy, position, look_at, up,
//          default_offset, near_clip}
// task:    name, start_q [n], layout (list|cnn_square), targets [[x, y, z], ...],
//          attitudes_deg [...] (when targets are given without attitudes, all are 0),
//          square_center [x, y, z], square_side, success_tolerance, penetration_fraction,
//          reference_point_offset, peg {...}, book {...}, hanger {...} (fields of
//          PegGeometry, BookGeometry, HangerGeometry with the same names)
#include <string>

#include <yaml-cpp/yaml.h>

#include "sim/scene_config.hpp"

namespace gpsplace::sim {

struct SceneConfig {
  PlantConfig plant;
  TaskConfig task = make_default_task_config(TaskKind::kPeg);
};

// `source` is the file name used in messages and to resolve a relative plant.urdf.
SceneConfig parse_scene_config(const YAML::Node& document, const std::string& source);

// Loads a YAML file and parses it as above; a missing file or invalid YAML is a ConfigError.
SceneConfig load_scene_config(const std::string& path);

// "peg" / "book" / "hanger" -> kind; false for anything else.
bool parse_task_kind(const std::string& name, TaskKind* kind);

}  // namespace gpsplace::sim
