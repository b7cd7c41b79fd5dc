// gpsplace_policy_holdout: how well the CNN's supervised step generalises to a trajectory it has
// not seen. Loads one policy step dumped by `gpsplace train --dump DIR` (policy_step_dump.hpp),
// holds out one sample index of this round in every condition, trains a fresh network (the
// config's architecture and seed, observation normalisation fitted on the training part) on the
// rest, and prints CSV: per weight decay and number of Adam steps the unweighted RMS action
// error (rad) on the training part and on the held-out part, beside the held-out targets' RMS
// and the error of an open-loop reference that knows the condition and time step (the mean of
// the training targets at that condition and step).
//
//   gpsplace_policy_holdout --dump DUMP/itr_002/policy_step --config host/configs/peg_cnn_fast.yaml
//       [--holdout-sample 3] [--weight-decay 0.005,0.5,2] [--steps 1000] [--rounds 3] [--isotropic]
//       [--condition M] [--blank-images] [--visited-only] [--per-step FILE]
// --condition keeps one condition's samples only; --blank-images sets every pixel to 0 (the
// network then sees the joints alone): together they separate what the image path and the
// joint path of the network can learn. With a dump of a run with cnn.perturbed_states the
// held-out sample's perturbed states are left out, and --visited-only leaves out all of them.
// --per-step writes, after the last round of the last λ, the held-out error, the held-out
// targets' RMS and the open-loop reference's error per time step t (CSV): where along the
// episode the network misses.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "cnn/observation_normalisation.hpp"
#include "cnn/policy_net.hpp"
#include "cnn/policy_trainer.hpp"
#include "train/cnn_train_config.hpp"
#include "train/policy_step_dump.hpp"

namespace {

using gpsplace::cnn::PolicyTrainingSet;

void append(const PolicyTrainingSet& from, size_t i, PolicyTrainingSet* to) {
  const size_t image = from.images.size() / from.count, J = from.joint_info.size() / from.count;
  const size_t dU = from.target_action.size() / from.count;
  to->images.insert(to->images.end(), from.images.begin() + i * image, from.images.begin() + (i + 1) * image);
  to->joint_info.insert(to->joint_info.end(), from.joint_info.begin() + i * J, from.joint_info.begin() + (i + 1) * J);
  to->target_action.insert(to->target_action.end(), from.target_action.begin() + i * dU,
                           from.target_action.begin() + (i + 1) * dU);
  to->precision.insert(to->precision.end(), from.precision.begin() + i * dU * dU,
                       from.precision.begin() + (i + 1) * dU * dU);
  ++to->count;
}

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) v.push_back(std::stod(item));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Held-out generalisation of the CNN policy step on a dumped training set"};
  std::string dump_dir, config_path, decays = "0.005";
  int holdout = 3, steps = 1000, rounds = 3;
  bool isotropic = false, blank_images = false, visited_only = false;
  int only_condition = -1;
  std::string per_step_path;
  app.add_option("--dump", dump_dir, "DIR/itr_<iii>/policy_step written by gpsplace train --dump DIR")->required();
  app.add_option("--config", config_path, "the CNN training config of the run (architecture, seed, Adam)")->required();
  app.add_option("--holdout-sample", holdout, "sample index (this round) held out in every condition");
  app.add_option("--weight-decay", decays, "comma-separated λ values to try");
  app.add_option("--steps", steps, "Adam steps per round")->check(CLI::Range(1, 1000000));
  app.add_option("--rounds", rounds, "rounds of --steps (a row each)")->check(CLI::Range(1, 1000));
  app.add_flag("--isotropic", isotropic, "weight every sample by s·I (precision_weighting: isotropic)");
  app.add_option("--condition", only_condition, "use this condition's samples only");
  app.add_flag("--blank-images", blank_images, "set every pixel to 0 (joints only)");
  app.add_flag("--visited-only", visited_only, "train on visited states only (leave out cnn.perturbed_states)");
  app.add_option("--per-step", per_step_path, "write the held-out errors per time step to this CSV file");
  CLI11_PARSE(app, argc, argv);

  gpsplace::host::CnnTrainConfig config;
  try {
    config = gpsplace::host::load_cnn_train_config(config_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace_policy_holdout: %s\n", e.what());
    return 2;
  }
  if (config.cnn.robot_input == gpsplace::host::CnnRobotInput::kTargetRelative) {
    // Its estimate is trained by the pose term, whose images a policy-step dump does not hold.
    std::fprintf(stderr, "gpsplace_policy_holdout: %s: key 'cnn.robot_input': target_relative is not supported "
                 "(no target-position images in a dump); use joints or state\n", config_path.c_str());
    return 2;
  }
  gpsplace::host::PolicyStepDump dump;
  std::string error;
  if (!gpsplace::host::read_policy_step_dump(dump_dir, &dump, &error)) {
    std::fprintf(stderr, "gpsplace_policy_holdout: %s\n", error.c_str());
    return 2;
  }
  gpsplace::cnn::CnnArchitecture arch = config.cnn.architecture;
  // The dump says what the network reads of the state (cnn.robot_input): [q; qd] or all of x.
  if (dump.set.count > 0) arch.joint_dim = static_cast<uint32_t>(dump.set.joint_info.size() / dump.set.count);
  if (dump.image_height != static_cast<int>(arch.image_height) || dump.image_width != static_cast<int>(arch.image_width)) {
    std::fprintf(stderr, "gpsplace_policy_holdout: %s: images are %dx%d, the config's network expects %ux%u\n",
                 dump_dir.c_str(), dump.image_width, dump.image_height, arch.image_width, arch.image_height);
    return 2;
  }
  PolicyTrainingSet train, test;
  std::vector<int> test_time_step, test_condition;  // per held-out sample
  const size_t dU = arch.action_dim;
  if (blank_images) std::fill(dump.set.images.begin(), dump.set.images.end(), uint8_t{0});
  auto used = [&](size_t i) { return only_condition < 0 || dump.condition[i] == only_condition; };
  // The held-out trajectory's visited states are the test set; the states the simulator placed
  // around it (cnn.perturbed_states) are in neither.
  for (size_t i = 0; i < dump.set.count; ++i) {
    if (!used(i)) continue;
    const bool held_out = dump.round[i] == 0 && dump.sample[i] == holdout;
    if (!held_out) {
      if (!visited_only || dump.perturbed[i] == 0) append(dump.set, i, &train);
    } else if (dump.perturbed[i] == 0) {
      append(dump.set, i, &test);
      test_time_step.push_back(dump.time_step[i]);
      test_condition.push_back(dump.condition[i]);
    }
  }
  if (test.count == 0 || train.count == 0) {
    std::fprintf(stderr, "gpsplace_policy_holdout: sample %d of this round is not in %s (or is all of it)\n", holdout,
                 dump_dir.c_str());
    return 2;
  }
  // Only the training part's weights matter: the held-out error is unweighted.
  if (isotropic) gpsplace::cnn::make_precisions_isotropic(&train, dU);
  // Open-loop reference: the mean training target of this round at (condition, time step).
  std::map<std::pair<int, int>, std::pair<std::vector<double>, int>> mean_target;
  for (size_t i = 0; i < dump.set.count; ++i) {
    if (!used(i) || dump.round[i] != 0 || dump.perturbed[i] != 0 || dump.sample[i] == holdout) continue;
    auto& [sum, n] = mean_target[{dump.condition[i], dump.time_step[i]}];
    sum.resize(dU, 0.0);
    for (size_t a = 0; a < dU; ++a) sum[a] += dump.set.target_action[i * dU + a];
    ++n;
  }
  double open_loop2 = 0.0;
  size_t open_loop_n = 0;
  std::map<int, double> open_loop2_at;  // per time step
  for (size_t i = 0; i < dump.set.count; ++i) {
    if (!used(i) || dump.round[i] != 0 || dump.perturbed[i] != 0 || dump.sample[i] != holdout) continue;
    const auto& [sum, n] = mean_target[{dump.condition[i], dump.time_step[i]}];
    for (size_t a = 0; a < dU && n > 0; ++a) {
      const double d = dump.set.target_action[i * dU + a] - sum[a] / n;
      open_loop2 += d * d;
      open_loop2_at[dump.time_step[i]] += d * d;
      ++open_loop_n;
    }
  }
  const double open_loop = open_loop_n ? std::sqrt(open_loop2 / open_loop_n) : NAN;
  std::printf("weight_decay,adam_steps,train_rms,heldout_rms,heldout_target_rms,open_loop_rms,train_samples,heldout_samples\n");
  std::unique_ptr<gpsplace::cnn::CnnPolicyNet> last_net;
  for (double lambda : parse_list(decays)) {
    last_net = std::make_unique<gpsplace::cnn::CnnPolicyNet>(arch, config.cnn.seed);
    gpsplace::cnn::CnnPolicyNet& net = *last_net;
    net.set_normalisation(gpsplace::cnn::fit_observation_normalisation(
        arch, train.images.data(), train.joint_info.data(), train.count, config.cnn.image_normalisation));
    gpsplace::cnn::PolicyTrainerConfig tc;
    tc.learning_rate = config.cnn.learning_rate;
    tc.weight_decay = lambda;
    tc.batch_size = static_cast<size_t>(config.cnn.batch_size);
    tc.iterations = static_cast<size_t>(steps);
    tc.seed = config.cnn.seed;
    gpsplace::cnn::PolicyTrainer trainer(&net, tc);
    for (int r = 1; r <= rounds; ++r) {
      const gpsplace::cnn::PolicyTrainReport report = trainer.train(train);
      if (report.status != gpsplace::cnn::PolicyTrainStatus::kOk) {
        std::fprintf(stderr, "gpsplace_policy_holdout: training stopped: %s\n",
                     gpsplace::cnn::policy_train_status_name(report.status));
        return 1;
      }
      const gpsplace::cnn::ActionRms held = gpsplace::cnn::action_rms(net, test, test.count);
      std::printf("%g,%d,%.5f,%.5f,%.5f,%.5f,%zu,%zu\n", lambda, r * steps, report.action_rms_error, held.error,
                  held.target, open_loop, train.count, test.count);
      std::fflush(stdout);
    }
  }
  if (!per_step_path.empty()) {
    // The network as the last λ's last round left it. Per time step: plain sums and the same in
    // the controller's metric, sqrt(Σ dᵀ Quu d / Σ tr Quu) (rad; equals the RMS for Quu = s I),
    // so that directions the cost does not feel count less.
    struct StepSums {
      double error2 = 0.0, target2 = 0.0;                   // Σ d², Σ u²
      double quu_error = 0.0, quu_target = 0.0, trace = 0.0;  // Σ dᵀQd, Σ uᵀQu, Σ tr Q
      size_t values = 0;
    };
    std::map<int, StepSums> at_step;
    const std::vector<float> mean = last_net->forward(test.images.data(), test.joint_info.data(), test.count);
    for (size_t k = 0; k < test.count; ++k) {
      StepSums& sums = at_step[test_time_step[k]];
      const float* u = test.target_action.data() + k * dU;
      const float* Q = test.precision.data() + k * dU * dU;
      for (size_t i = 0; i < dU; ++i) {
        const double di = u[i] - mean[k * dU + i];
        sums.error2 += di * di;
        sums.target2 += double(u[i]) * u[i];
        sums.trace += Q[i * dU + i];
        for (size_t j = 0; j < dU; ++j) {
          sums.quu_error += di * Q[i * dU + j] * (u[j] - mean[k * dU + j]);
          sums.quu_target += double(u[i]) * Q[i * dU + j] * u[j];
        }
      }
      sums.values += dU;
    }
    FILE* f = std::fopen(per_step_path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "gpsplace_policy_holdout: cannot write %s\n", per_step_path.c_str());
      return 2;
    }
    std::fprintf(f, "time_step,heldout_rms,heldout_target_rms,open_loop_rms,heldout_quu_rms,heldout_target_quu_rms,values\n");
    for (const auto& [t, sums] : at_step) {
      const double n = static_cast<double>(sums.values);
      std::fprintf(f, "%d,%.5f,%.5f,%.5f,%.5f,%.5f,%zu\n", t, std::sqrt(sums.error2 / n), std::sqrt(sums.target2 / n),
                   std::sqrt(open_loop2_at[t] / n), std::sqrt(sums.quu_error / sums.trace),
                   std::sqrt(sums.quu_target / sums.trace), sums.values);
    }
    std::fclose(f);
  }
  return 0;
}
