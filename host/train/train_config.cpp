#include "train/train_config.hpp"

#include <yaml-cpp/yaml.h>

#include "config/yaml_section.hpp"
#include "sim/config_yaml.hpp"

namespace gpsplace::host {

namespace {

void read_algorithm_sections(YamlSection& root, TrainConfig* c) {
  YamlSection train = root.section("train");
  c->iterations = train.integer("iterations", c->iterations, 1, 10000);
  c->samples_per_condition = train.integer("samples_per_condition", c->samples_per_condition, 1, 1000);
  c->seed = train.seed("seed", c->seed);
  c->threads = train.integer("threads", c->threads, 1, 64);
  c->max_increment = train.number("max_increment", c->max_increment, 1e-6, 3.2);
  train.reject_unknown_keys();

  YamlSection cost = root.section("cost");
  c->cost.alpha1 = cost.number("alpha1", c->cost.alpha1, 0.0, 1e9);
  c->cost.alpha2 = cost.number("alpha2", c->cost.alpha2, 0.0, 1e9);
  c->cost.rho = cost.number("rho", c->cost.rho, 1e-15, 1e3);
  const std::string weights = cost.text("weights", "paper");
  const auto mode = gps::parse_time_weight_mode(weights);
  if (!mode) cost.fail("weights", "one of paper, linear, constant, got '" + weights + "'");
  c->cost.weights = *mode;
  c->cost.final_weight = cost.number("final_weight", c->cost.final_weight, 0.0, 1e6);
  c->cost.action_weight = cost.number("action_weight", c->cost.action_weight, 0.0, 1e9);
  YamlSection approach = cost.section("approach");
  c->cost.approach_height = approach.number("height", c->cost.approach_height, -10.0, 10.0);
  c->cost.approach_steps = approach.integer("steps", c->cost.approach_steps, 0, c->plant.horizon);
  c->cost.approach_weight = approach.number("weight", c->cost.approach_weight, 0.0, 1e6);
  if (cost.has("approach") && c->cost.approach_steps == 0) approach.fail("steps", "1 to the horizon T");
  approach.reject_unknown_keys();
  cost.reject_unknown_keys();

  YamlSection init = root.section("init");
  c->init.var = init.number("var", c->init.var, 1e-12, 10.0);
  c->init.stiffness = init.number("stiffness", c->init.stiffness, 0.0, 1e9);
  c->init.stiffness_vel = init.number("stiffness_vel", c->init.stiffness_vel, 0.0, 1e9);
  c->init.action_cost = init.number("action_cost", c->init.action_cost, 1e-12, 1e9);
  init.reject_unknown_keys();

  YamlSection dyn = root.section("dynamics");
  c->use_gmm_prior = dyn.boolean("use_prior", c->use_gmm_prior);
  c->fit.regularization = dyn.number("regularization", c->fit.regularization, 0.0, 1.0);
  c->fit.initial_state_var = dyn.number("initial_state_var", c->fit.initial_state_var, 1e-15, 1.0);
  YamlSection prior = dyn.section("prior");
  c->prior.max_samples = prior.integer("max_samples", c->prior.max_samples, 1, 100000);
  c->prior.min_samples_per_cluster =
      prior.integer("min_samples_per_cluster", c->prior.min_samples_per_cluster, 1, 100000);
  c->prior.max_clusters = prior.integer("max_clusters", c->prior.max_clusters, 1, 1000);
  c->prior.strength = prior.number("strength", c->prior.strength, 0.0, 1e6);
  prior.reject_unknown_keys();
  dyn.reject_unknown_keys();

  YamlSection opt = root.section("traj_opt");
  c->traj_opt.base_kl_step = opt.number("base_kl_step", c->traj_opt.base_kl_step, 1e-9, 1e6);
  c->traj_opt.kl_tolerance = opt.number("kl_tolerance", c->traj_opt.kl_tolerance, 1e-6, 1.0);
  c->traj_opt.max_iterations = opt.integer("max_iterations", c->traj_opt.max_iterations, 1, 10000);
  c->initial_step_mult = opt.number("initial_step_mult", c->initial_step_mult, 1e-6, 1e6);
  c->step.min_step_mult = opt.number("min_step_mult", c->step.min_step_mult, 1e-9, 1e6);
  c->step.max_step_mult = opt.number("max_step_mult", c->step.max_step_mult, 1e-9, 1e6);
  if (c->step.min_step_mult > c->step.max_step_mult) {
    opt.fail("min_step_mult", "a value <= max_step_mult");
  }
  opt.reject_unknown_keys();
}

}  // namespace

TrainConfig default_train_config(const std::string& task) {
  TrainConfig c;
  if (task == "peg") {
    c.task = sim::make_default_task_config(sim::TaskKind::kPeg);
  } else if (task == "book") {
    c.task = sim::make_default_task_config(sim::TaskKind::kBook);
  } else if (task == "hanger") {
    c.task = sim::make_default_task_config(sim::TaskKind::kHanger);
  } else {
    throw ConfigError("unknown task '" + task + "': expected peg, book or hanger");
  }
  return c;
}

TrainConfig load_train_config(const std::string& path) {
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the config file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": not valid YAML: " + e.what());
  }
  if (!doc.IsMap()) throw ConfigError(path + ": the config must be a YAML map");
  TrainConfig c;
  c.source_file = path;
  sim::SceneConfig scene = sim::parse_scene_config(doc, path);
  c.plant = scene.plant;
  c.task = scene.task;
  YamlSection root(doc, path, "");
  root.section("plant");  // parsed by sim
  root.section("task");
  read_algorithm_sections(root, &c);
  c.policy = root.text("policy", "lg");
  if (c.policy != "lg" && c.policy != "cnn") root.fail("policy", "lg or cnn, got '" + c.policy + "'");
  // The CNN policy's sections are read by load_cnn_train_config (train/cnn_train_config.hpp).
  for (const char* key : {"cnn", "badmm", "sampling"}) {
    if (root.has(key) && c.policy != "cnn") root.fail(key, "no such section unless policy: cnn");
    root.section(key);
  }
  root.reject_unknown_keys();
  return c;
}

}  // namespace gpsplace::host
