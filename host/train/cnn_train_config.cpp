#include "train/cnn_train_config.hpp"

#include <yaml-cpp/yaml.h>

#include "config/yaml_section.hpp"

namespace gpsplace::host {

const char* robot_input_name(CnnRobotInput input) {
  switch (input) {
    case CnnRobotInput::kJoints: return "joints";
    case CnnRobotInput::kState: return "state";
    case CnnRobotInput::kTargetRelative: return "target_relative";
  }
  return "unknown";
}

const char* unread_robot_inputs_name(UnreadRobotInputs unread) {
  switch (unread) {
    case UnreadRobotInputs::kNone: return "none";
    case UnreadRobotInputs::kJointAngles: return "joint_angles";
    case UnreadRobotInputs::kJoints: return "joints";
    case UnreadRobotInputs::kJointsAndPointVelocities: return "joints_and_point_velocities";
  }
  return "unknown";
}

std::vector<bool> unread_robot_input_mask(UnreadRobotInputs unread, int n, int J) {
  if (n < 1 || J < 2 * n) return {};
  std::vector<bool> mask(static_cast<size_t>(J), false);
  auto set_range = [&](int begin, int end) {
    for (int j = begin; j < end; ++j) mask[static_cast<size_t>(j)] = true;
  };
  switch (unread) {
    case UnreadRobotInputs::kNone: break;
    case UnreadRobotInputs::kJointAngles: set_range(0, n); break;
    case UnreadRobotInputs::kJoints: set_range(0, 2 * n); break;
    case UnreadRobotInputs::kJointsAndPointVelocities: {
      const int point_entries = J - 2 * n;  // 6P: the points, then their velocities
      if (point_entries < 6 || point_entries % 6 != 0) return {};
      set_range(0, 2 * n);
      set_range(2 * n + point_entries / 2, J);
      break;
    }
  }
  return mask;
}

const char* network_selection_name(NetworkSelection selection) {
  switch (selection) {
    case NetworkSelection::kLastIteration: return "last_iteration";
    case NetworkSelection::kBestTrainingRuns: return "best_training_runs";
    case NetworkSelection::kBestFloatAndInt8Runs: return "best_float_and_int8_runs";
    case NetworkSelection::kWeightAverage: return "weight_average";
  }
  return "unknown";
}

bool parse_trust_region(const std::string& text, TrustRegion* out) {
  if (text == "controller") {
    *out = TrustRegion::kController;
  } else if (text == "policy") {
    *out = TrustRegion::kPolicy;
  } else {
    return false;
  }
  return true;
}

CnnTrainConfig load_cnn_train_config(const std::string& path) {
  CnnTrainConfig c;
  c.base = load_train_config(path);  // every other section, and the file's existence
  if (c.base.policy != "cnn") {
    throw ConfigError(path + ": key 'policy': expected cnn for CNN training, got '" + c.base.policy + "'");
  }
  const YAML::Node doc = YAML::LoadFile(path);
  YamlSection root(doc, path, "");

  YamlSection cnn = root.section("cnn");
  const std::string arch = cnn.text("architecture", "table_i");
  if (arch == "table_i") {
    c.cnn.architecture = cnn::CnnArchitecture::table_i();
  } else if (arch == "section_iv_a3") {
    c.cnn.architecture = cnn::CnnArchitecture::section_iv_a3();
  } else {
    cnn.fail("architecture", "table_i or section_iv_a3, got '" + arch + "'");
  }
  cnn::CnnArchitecture& a = c.cnn.architecture;
  a.conv1_channels = static_cast<uint32_t>(cnn.integer("conv1_channels", static_cast<int>(a.conv1_channels), 1, 64));
  a.conv2_channels = static_cast<uint32_t>(cnn.integer("conv2_channels", static_cast<int>(a.conv2_channels), 1, 64));
  a.pool_after_conv2 = cnn.boolean("pool_after_conv2", a.pool_after_conv2);
  a.fc1_outputs = static_cast<uint32_t>(cnn.integer("fc1_outputs", static_cast<int>(a.fc1_outputs), 0, 1024));
  a.fc2_outputs = static_cast<uint32_t>(cnn.integer("fc2_outputs", static_cast<int>(a.fc2_outputs), 1, 1024));
  a.linear_skip = cnn.boolean("linear_skip", a.linear_skip);
  const std::string features = cnn.text("image_features", "flatten");
  if (features == "flatten") {
    a.soft_argmax = false;
  } else if (features == "soft_argmax") {
    a.soft_argmax = true;
  } else {
    cnn.fail("image_features", "flatten or soft_argmax, got '" + features + "'");
  }
  const std::string robot = cnn.text("robot_input", "joints");
  if (robot == "joints") {
    c.cnn.robot_input = CnnRobotInput::kJoints;
  } else if (robot == "state") {
    c.cnn.robot_input = CnnRobotInput::kState;
  } else if (robot == "target_relative") {
    c.cnn.robot_input = CnnRobotInput::kTargetRelative;
  } else {
    cnn.fail("robot_input", "joints, state or target_relative, got '" + robot + "'");
  }
  const std::string unread = cnn.text("unread_robot_inputs", "none");
  if (unread == "none") {
    c.cnn.unread_robot_inputs = UnreadRobotInputs::kNone;
  } else if (unread == "joint_angles") {
    c.cnn.unread_robot_inputs = UnreadRobotInputs::kJointAngles;
  } else if (unread == "joints") {
    c.cnn.unread_robot_inputs = UnreadRobotInputs::kJoints;
  } else if (unread == "joints_and_point_velocities") {
    c.cnn.unread_robot_inputs = UnreadRobotInputs::kJointsAndPointVelocities;
    if (c.cnn.robot_input == CnnRobotInput::kJoints) {
      cnn.fail("unread_robot_inputs", "none, joint_angles or joints with robot_input: joints (the network reads no points)");
    }
  } else {
    cnn.fail("unread_robot_inputs",
             "none, joint_angles, joints or joints_and_point_velocities, got '" + unread + "'");
  }
  a.image_to_fc2 = cnn.boolean("image_to_fc2", a.image_to_fc2);
  c.cnn.phase_input = cnn.boolean("phase_input", c.cnn.phase_input);
  c.cnn.softmax_gain = cnn.number("softmax_gain", c.cnn.softmax_gain, 1e-3, 1e3);
  a.image_width = static_cast<uint32_t>(c.base.plant.camera.width);
  a.image_height = static_cast<uint32_t>(c.base.plant.camera.height);
  a.image_channels = 3;
  c.cnn.learning_rate = cnn.number("learning_rate", c.cnn.learning_rate, 1e-9, 10.0);
  c.cnn.final_learning_rate = cnn.number("final_learning_rate", -1.0, 0.0, c.cnn.learning_rate);
  c.cnn.weight_decay = cnn.number("weight_decay", c.cnn.weight_decay, 0.0, 1e3);
  c.cnn.batch_size = cnn.integer("batch_size", c.cnn.batch_size, 1, 100000);
  c.cnn.train_steps = cnn.integer("train_steps", c.cnn.train_steps, 1, 1000000);
  c.cnn.head_train_steps = cnn.integer("head_train_steps", c.cnn.head_train_steps, 0, 10000000);
  c.cnn.head_batch_size = cnn.integer("head_batch_size", c.cnn.head_batch_size, 0, 100000);
  c.cnn.seed = cnn.seed("seed", c.cnn.seed);
  const std::string norm = cnn.text("image_normalisation", "per_channel");
  if (norm == "global") {
    c.cnn.image_normalisation = cnn::ImageNormalisation::kGlobal;
  } else if (norm == "per_channel") {
    c.cnn.image_normalisation = cnn::ImageNormalisation::kPerChannel;
  } else {
    cnn.fail("image_normalisation", "global or per_channel, got '" + norm + "'");
  }
  c.cnn.calibration_samples = cnn.integer("calibration_samples", c.cnn.calibration_samples, 1, 100000);
  c.cnn.calibration_joint_coverage =
      cnn.number("calibration_joint_coverage", c.cnn.calibration_joint_coverage, 0.5, 1.0);
  const std::string fc2_scales = cnn.text("calibration_fc2_scales", "per_tensor");
  if (fc2_scales != "per_tensor" && fc2_scales != "per_channel") {
    cnn.fail("calibration_fc2_scales", "per_tensor or per_channel, got '" + fc2_scales + "'");
  }
  c.cnn.calibration_fc2_channel_scales = fc2_scales == "per_channel";
  c.cnn.int8_head_bits = cnn.integer("int8_head_bits", c.cnn.int8_head_bits, 8, 16);
  if (c.cnn.int8_head_bits != 8 && c.cnn.int8_head_bits != 16) {
    cnn.fail("int8_head_bits", "8 or 16, got " + std::to_string(c.cnn.int8_head_bits));
  }
  if (c.cnn.int8_head_bits == 16 && c.cnn.calibration_fc2_channel_scales) {
    cnn.fail("int8_head_bits", "16 is not combined with calibration_fc2_scales: per_channel");
  }
  YamlSection tuning = cnn.section("int8_tuning");
  c.cnn.int8_tuning_steps = tuning.integer("steps", c.cnn.int8_tuning_steps, 0, 1000000);
  c.cnn.int8_tuning_learning_rate = tuning.number("learning_rate", c.cnn.int8_tuning_learning_rate, 1e-9, 1.0);
  c.cnn.int8_tuning_batch_size = tuning.integer("batch_size", c.cnn.int8_tuning_batch_size, 1, 100000);
  c.cnn.int8_tuning_check_every = tuning.integer("check_every", c.cnn.int8_tuning_check_every, 1, 1000000);
  const std::string tuning_selection = tuning.text("selection", "smallest_gap");
  if (tuning_selection != "smallest_gap" && tuning_selection != "training_runs") {
    tuning.fail("selection", "smallest_gap or training_runs, got '" + tuning_selection + "'");
  }
  c.cnn.int8_tuning_by_training_runs = tuning_selection == "training_runs";
  tuning.reject_unknown_keys();
  if (c.cnn.int8_tuning_steps > 0 && c.cnn.calibration_fc2_channel_scales) {
    cnn.fail("int8_tuning", "not combined with calibration_fc2_scales: per_channel");
  }
  c.cnn.replay_iterations = cnn.integer("replay_iterations", c.cnn.replay_iterations, 1, 1000);
  c.cnn.refit_joint_normalisation = cnn.boolean("refit_joint_normalisation", c.cnn.refit_joint_normalisation);
  const std::string weighting = cnn.text("precision_weighting", "controller");
  if (weighting == "controller") {
    c.cnn.precision_weighting = PrecisionWeighting::kController;
  } else if (weighting == "task_curvature") {
    c.cnn.precision_weighting = PrecisionWeighting::kTaskCurvature;
  } else if (weighting == "unit_trace") {
    c.cnn.precision_weighting = PrecisionWeighting::kUnitTrace;
  } else if (weighting == "isotropic") {
    c.cnn.precision_weighting = PrecisionWeighting::kIsotropic;
  } else {
    cnn.fail("precision_weighting",
             "controller, task_curvature, unit_trace or isotropic, got '" + weighting + "'");
  }
  YamlSection perturbed = cnn.section("perturbed_states");
  PerturbedStateConfig& ps = c.cnn.perturbed_states;
  ps.per_step = perturbed.integer("per_step", ps.per_step, 0, 1000);
  ps.joint_sigma = perturbed.number("joint_sigma", ps.joint_sigma, 0.0, 1.0);
  ps.velocity_sigma = perturbed.number("velocity_sigma", ps.velocity_sigma, 0.0, 100.0);
  perturbed.reject_unknown_keys();
  c.cnn.cross_condition_states = cnn.integer("cross_condition_states", c.cnn.cross_condition_states, 0, 100);
  YamlSection shifted = cnn.section("shifted_states");
  ShiftedStateConfig& ss = c.cnn.shifted_states;
  ss.per_episode = shifted.integer("per_episode", ss.per_episode, 0, 100);
  ss.margin = shifted.number("margin", ss.margin, 0.0, 0.5);
  shifted.reject_unknown_keys();
  c.cnn.late_step_weight = cnn.number("late_step_weight", c.cnn.late_step_weight, 1.0, 1000.0);
  YamlSection pose = cnn.section("pose_regression");
  PoseRegressionSettings& pr = c.cnn.pose_regression;
  pr.images_per_iteration = pose.integer("images_per_iteration", pr.images_per_iteration, 0, 100000);
  pr.weight = pose.number("weight", pr.weight, 0.0, 1e6);
  pr.margin = pose.number("margin", pr.margin, 0.0, 1.0);
  pr.pool = pose.integer("pool", pr.pool, 1, 1000000);
  pr.holdout = pose.integer("holdout", pr.holdout, 0, 100000);
  pr.object_offset = pose.boolean("object_offset", pr.object_offset);
  pr.arm_follows_target = pose.number("arm_follows_target", pr.arm_follows_target, 0.0, 1.0);
  pose.reject_unknown_keys();
  const std::string selection = cnn.text("network_selection", "last_iteration");
  bool selection_known = false;
  for (NetworkSelection s : {NetworkSelection::kLastIteration, NetworkSelection::kBestTrainingRuns,
                             NetworkSelection::kBestFloatAndInt8Runs, NetworkSelection::kWeightAverage}) {
    if (selection == network_selection_name(s)) {
      c.cnn.network_selection = s;
      selection_known = true;
    }
  }
  if (!selection_known) {
    cnn.fail("network_selection", "last_iteration, best_training_runs, best_float_and_int8_runs or weight_average, got '" +
                                      selection + "'");
  }
  if (cnn.has("selection_targets")) {
    if (c.cnn.network_selection != NetworkSelection::kBestTrainingRuns &&
        c.cnn.network_selection != NetworkSelection::kBestFloatAndInt8Runs) {
      cnn.fail("selection_targets", "absent unless network_selection: best_training_runs or best_float_and_int8_runs");
    }
    c.cnn.selection_targets = cnn.integer("selection_targets", c.cnn.selection_targets, 0, 1000);
  }
  if (cnn.has("selection_rank")) {
    if (c.cnn.selection_targets <= 0) cnn.fail("selection_rank", "absent unless selection_targets > 0");
    const std::string rank = cnn.text("selection_rank", "pooled");
    if (rank != "pooled" && rank != "vertices_first") {
      cnn.fail("selection_rank", "pooled or vertices_first, got '" + rank + "'");
    }
    c.cnn.selection_vertices_first = rank == "vertices_first";
  }
  if (cnn.has("weight_average_networks")) {
    if (c.cnn.network_selection != NetworkSelection::kWeightAverage) {
      cnn.fail("weight_average_networks", "absent unless network_selection: weight_average");
    }
    c.cnn.weight_average_networks = cnn.integer("weight_average_networks", c.cnn.weight_average_networks, 2, 100000);
  }
  if (c.cnn.network_selection == NetworkSelection::kWeightAverage && c.cnn.refit_joint_normalisation) {
    // Each refit rescales the first layer's joint weights: networks of different steps then
    // read differently normalised inputs, and their mean is not a network of either.
    cnn.fail("network_selection",
             "last_iteration, best_training_runs or best_float_and_int8_runs with refit_joint_normalisation: true");
  }
  cnn.reject_unknown_keys();
  if (c.cnn.robot_input == CnnRobotInput::kTargetRelative) {
    // The estimate is the pose term's head: without the term nothing says p̂ is the target.
    if (pr.images_per_iteration == 0) {
      cnn.fail("robot_input", "joints or state without cnn.pose_regression (target_relative trains its target "
                              "estimate with it)");
    }
    if (pr.object_offset) pose.fail("object_offset", "false with robot_input: target_relative");
    if (c.cnn.refit_joint_normalisation) cnn.fail("refit_joint_normalisation", "false with robot_input: target_relative");
  } else if (!a.image_to_fc2) {
    cnn.fail("image_to_fc2", "true without robot_input: target_relative (the image would not reach the action)");
  }
  // Each pool halves the map; the soft-argmax needs a map of at least 2x2.
  const uint32_t min_side = a.pool_after_conv2 ? 8 : 4;
  if (a.image_width < min_side || a.image_height < min_side) {
    throw ConfigError(path + ": key 'plant.camera': the CNN needs images of at least " + std::to_string(min_side) +
                      "x" + std::to_string(min_side) + " pixels");
  }

  YamlSection badmm = root.section("badmm");
  const std::string trust_region = badmm.text("trust_region", "controller");
  if (!parse_trust_region(trust_region, &c.badmm.trust_region)) {
    badmm.fail("trust_region", "controller or policy, got '" + trust_region + "'");
  }
  if (badmm.has("policy_centre_max_gap_cm")) {
    if (c.badmm.trust_region != TrustRegion::kPolicy) {
      badmm.fail("policy_centre_max_gap_cm", "absent unless trust_region: policy");
    }
    c.badmm.policy_centre_max_gap_cm = badmm.number("policy_centre_max_gap_cm", 0.0, 0.0, 1e6);
  }
  if (badmm.has("policy_centre_from_iteration")) {
    if (c.badmm.trust_region != TrustRegion::kPolicy) {
      badmm.fail("policy_centre_from_iteration", "absent unless trust_region: policy");
    }
    c.badmm.policy_centre_from_iteration =
        badmm.integer("policy_centre_from_iteration", c.badmm.policy_centre_from_iteration, 1, 100000);
  }
  c.badmm.inner_iterations = badmm.integer("inner_iterations", c.badmm.inner_iterations, 1, 100);
  if (c.badmm.trust_region == TrustRegion::kPolicy && c.badmm.inner_iterations != 1) {
    // π̂ is fitted once per sampling round, on the network that sampled it.
    badmm.fail("inner_iterations", "1 with trust_region: policy");
  }
  BadmmDualConfig& d = c.badmm.dual;
  d.policy_dual_rate = badmm.number("policy_dual_rate", d.policy_dual_rate, 0.0, 1e6);
  d.policy_dual_rate_gain = badmm.number("policy_dual_rate_gain", d.policy_dual_rate_gain, 0.0, 1e6);
  d.lg_step_schedule = {badmm.number("lg_step", d.lg_step_schedule.front(), 0.0, 1e9)};
  d.initial_weight = badmm.number("initial_weight", d.initial_weight, 0.0, 1e9);
  d.max_weight = badmm.number("max_weight", d.max_weight, 0.0, 1e12);
  if (d.initial_weight > d.max_weight) badmm.fail("initial_weight", "a value <= max_weight");
  YamlSection lin = badmm.section("linearisation");
  PolicyLinearisationConfig& l = c.badmm.linearisation;
  const std::string method = lin.text("method", "regression");
  if (method == "regression") {
    c.badmm.linearisation_method = PolicyLinearisationMethod::kRegression;
  } else if (method == "network_jacobian") {
    c.badmm.linearisation_method = PolicyLinearisationMethod::kNetworkJacobian;
  } else {
    lin.fail("method", "regression or network_jacobian, got '" + method + "'");
  }
  l.prior_mean_strength = lin.number("prior_mean_strength", l.prior_mean_strength, 0.0, 1e9);
  l.prior_pseudo_counts = lin.number("prior_pseudo_counts", l.prior_pseudo_counts, 0.0, 1e9);
  l.regularization = lin.number("regularization", l.regularization, 0.0, 1e3);
  lin.reject_unknown_keys();
  badmm.reject_unknown_keys();

  YamlSection sampling = root.section("sampling");
  const std::string scheme = sampling.text("scheme", "epsilon_greedy");
  if (!parse_sampling_scheme(scheme, &c.sampling.scheme)) {
    sampling.fail("scheme", "epsilon_greedy or controller, got '" + scheme + "'");
  }
  c.sampling.epsilon = sampling.number("epsilon", c.sampling.epsilon, 0.0, 1.0);
  c.sampling.label_runs = sampling.integer("label_runs", c.sampling.label_runs, 0, 100);
  sampling.reject_unknown_keys();
  if (c.sampling.scheme == SamplingScheme::kEpsilonGreedy && c.base.samples_per_condition < 2) {
    throw ConfigError(path + ": key 'train.samples_per_condition': epsilon_greedy sampling needs N >= 2");
  }
  return c;
}

}  // namespace gpsplace::host
