#include "train/badmm_trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>

#include "blob/blob_writer.hpp"
#include "cnn/cnn_export.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn/cnn_weight_average.hpp"
#include "cnn/observation_normalisation.hpp"
#include "cnn/policy_net.hpp"
#include "cnn/policy_trainer.hpp"
#include "cnn/target_estimate_fold.hpp"
#include "config/yaml_section.hpp"
#include "gps/cost_placement.hpp"
#include "gps/lqg_forward.hpp"
#include "gps/step_adjust.hpp"
#include "gps/traj_opt_kl.hpp"
#include "gps/trajectory_kl.hpp"
#include "train/badmm_cost.hpp"
#include "train/badmm_dual.hpp"
#include "train/badmm_policy_linearisation.hpp"
#include "train/cnn_blob.hpp"
#include "train/cnn_rollout.hpp"
#include "train/controller_export.hpp"
#include "train/lg_trainer.hpp"
#include "train/policy_jacobian_linearisation.hpp"
#include "train/shifted_states.hpp"
#include "train/target_position_images.hpp"
#include "train/training_runs_record.hpp"

namespace gpsplace::host {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// One kept trajectory with its observations (and the simulator's states around them, with
// cnn.perturbed_states).
struct KeptSample {
  Rollout rollout;
  ObservationLog observations;
  SampleMethod method = SampleMethod::kController;
  PerturbedStates perturbed;
  ShiftedStates shifted;  // cnn.shifted_states: the episode carried to other targets
};

// One sampling round of a condition: the kept trajectories (dynamics, cost, dual step, policy
// step) and the CNN episodes only the policy step learns from (sampling.label_runs).
struct SamplingRound {
  std::vector<KeptSample> kept;
  std::vector<KeptSample> label_only;
};

struct ConditionLearner {
  gps::PlacementCostConfig cost;
  gps::LinearGaussianPolicy policy;  // the controller sampled this iteration (T + 1 steps)
  gps::DynamicsPriorGmm prior;
  double step_mult = 1.0, eta = 1.0;
  bool has_previous = false;
  gps::LinearGaussianDynamics previous_dynamics;
  gps::QuadraticCost previous_cost;
  gps::LinearGaussianPolicy previous_policy;
  BadmmPolicyTerms terms;
  // This iteration.
  std::vector<KeptSample> samples;
  // The last cnn.replay_iterations rounds, newest last (this round's included once the round
  // is sampled): the policy step's states for this condition.
  std::deque<SamplingRound> replay;
  gps::LinearGaussianDynamics dynamics;
  gps::QuadraticCost cost_now;
  gps::LinearGaussianPolicy sampled_policy;      // the trust region's centre (TrustRegion)
  gps::LinearGaussianPolicy sampled_controller;  // the controller that was sampled
  std::vector<Eigen::MatrixXd> precision;    // Quu_t of the new controller
};

struct ConditionOutcome {
  CnnConditionIterationStats stats;
  // The camera images of this round's noiseless controller and CNN runs (T x H x W x C bytes):
  // where the network's target estimate is checked at every step (log.csv estimate_cm_*,
  // estimates.csv), whether or not the run was kept.
  std::vector<uint8_t> controller_images, cnn_images;
  double seconds_sampling = 0.0, seconds_dynamics = 0.0, seconds_traj_opt = 0.0;
  std::string error;
};

double trajectory_cost(const gps::PlacementCostConfig& cost, const Rollout& r) {
  gps::CostDerivatives d;
  if (gps::placement_cost_derivatives(cost, r.X, r.U, &d) != gps::Status::kOk) return NAN;
  return d.l.sum();
}

std::vector<float> lower_cholesky_rowmajor(const Eigen::MatrixXd& covariance) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success) throw std::runtime_error("the policy covariance is not positive definite");
  const Eigen::MatrixXd L = llt.matrixL();
  std::vector<float> out(L.size());
  for (int i = 0; i < L.rows(); ++i)
    for (int j = 0; j < L.cols(); ++j) out[i * L.cols() + j] = j <= i ? static_cast<float>(L(i, j)) : 0.0f;
  return out;
}

std::vector<uint8_t> cnn_blob_of(const std::vector<gps::LinearGaussianPolicy>& controllers, int T,
                                 const DeploymentInfo& info, const cnn::CnnPolicyNet& net) {
  const std::vector<uint8_t> section =
      cnn::export_cnn_section_float32(cnn::deployable_weights(net.weights(), net.normalisation()));
  if (section.empty()) throw std::runtime_error("internal: the CNN weights do not match the architecture");
  return cnn_policy_blob(export_controller_blob(controllers, T, info), section,
                         cnn::export_observation_normalisation_section(net.normalisation()));
}

// The target estimate's constants (cnn_float_weights.hpp) for the object's P points, whose
// inputs start at `first_input` (x = [q; qd; points; ...]): the fixture at p̂'s target c + h ⊙ p̂
// on the labelled axes carries its points rigidly, so x*_k = x*_k(c) + h_a p̂_a. `centre_points`:
// the points' targets with the fixture at c. Returns false (weights unchanged) on a size mismatch.
bool set_target_points(const TargetPositionBox& box, const std::vector<Eigen::Vector3d>& centre_points,
                       int first_input, cnn::CnnFloatWeights* w) {
  const size_t outputs = box.outputs(), J = w->relative_input.size();
  const size_t end = static_cast<size_t>(first_input) + 3 * centre_points.size();
  if (end > J || w->target_points_map.size() != J * outputs || w->target_points_offset.size() != J) return false;
  for (size_t k = 0; k < centre_points.size(); ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      const size_t j = static_cast<size_t>(first_input) + 3 * k + static_cast<size_t>(axis);
      w->relative_input[j] = 1.0f;
      w->target_points_offset[j] = static_cast<float>(centre_points[k][axis]);
      for (size_t l = 0; l < outputs; ++l) {
        if (box.axes[l] == axis) w->target_points_map[j * outputs + l] = static_cast<float>(box.half_range[axis]);
      }
    }
  }
  return true;
}

// Round `itr`'s trust-region centre: π̂ needs a trained network (itr > 0), and the rounds
// before policy_centre_from_iteration are BADMM's.
TrustRegion trust_region_of_round(const BadmmSettings& badmm, int itr) {
  return badmm.trust_region == TrustRegion::kPolicy && itr > 0 && itr >= badmm.policy_centre_from_iteration
             ? TrustRegion::kPolicy
             : TrustRegion::kController;
}

// The trajectory step (a) of one condition, centred on L.sampled_policy: on the BADMM cost
// with the controller as the trust region's centre, on the plain KL-augmented task cost with
// the CNN's linearisation as the centre (TrustRegion::kPolicy; L.sampled_policy is π̂ then).
std::string trajectory_step(const TrainConfig& base, TrustRegion trust_region, ConditionLearner& L,
                            gps::KlTrajOptResult* opt) {
  const gps::EtaCostBuilder builder = [&L, trust_region](double eta, gps::QuadraticCost* out) {
    if (trust_region == TrustRegion::kPolicy) return gps::kl_augmented_cost(L.cost_now, L.sampled_policy, eta, out);
    return badmm_augmented_cost(L.cost_now, L.sampled_policy, L.terms, eta, out);
  };
  const gps::Status st =
      gps::optimize_trajectory_kl(L.dynamics, L.sampled_policy, builder, L.step_mult, L.eta, base.traj_opt, opt);
  if (st != gps::Status::kOk) return std::string("trajectory optimisation: ") + gps::status_name(st);
  L.policy = opt->backward.policy;
  L.precision = opt->backward.Quu;
  L.eta = opt->eta;
  return "";
}

// One condition's kept samples as the network reads them (T steps each, one batch).
ConditionObservations condition_observations(const std::vector<KeptSample>& samples, int T, size_t image_bytes,
                                             size_t J) {
  ConditionObservations o;
  o.steps = T;
  const size_t steps = static_cast<size_t>(T);
  for (const KeptSample& k : samples) {
    o.images.insert(o.images.end(), k.observations.images.begin(), k.observations.images.begin() + steps * image_bytes);
    o.joint_info.insert(o.joint_info.end(), k.observations.joint_info.begin(),
                        k.observations.joint_info.begin() + steps * J);
    o.X.push_back(k.rollout.X);
  }
  return o;
}

// The CNN's mean actions at those observations, T × dU per sample.
std::vector<Eigen::MatrixXd> network_means(const cnn::CnnPolicyNet& net, const ConditionObservations& o, int dU) {
  const size_t steps = static_cast<size_t>(o.steps);
  const std::vector<float> mean = net.forward(o.images.data(), o.joint_info.data(), o.X.size() * steps);
  std::vector<Eigen::MatrixXd> out;
  for (size_t s = 0; s < o.X.size(); ++s) {
    Eigen::MatrixXd a(o.steps, dU);
    for (int t = 0; t < o.steps; ++t)
      for (int i = 0; i < dU; ++i) a(t, i) = mean[(s * steps + static_cast<size_t>(t)) * static_cast<size_t>(dU) + i];
    out.push_back(a);
  }
  return out;
}

// A network the run may deploy instead of its last (cnn.network_selection: best_training_runs),
// with what the export needs of it: its float blob as sampled, the controllers in that blob, the
// raw weights and normalisation (for int8), and the policy step's set that trained it (int8
// calibration and the int8 action error).
struct NetworkCandidate {
  int iteration = -1;
  TrainingRunsRecord record;
  std::vector<uint8_t> blob;
  std::vector<gps::LinearGaussianPolicy> controllers;
  cnn::CnnFloatWeights weights;
  cnn::ObservationNormalisation normalisation;
  cnn::PolicyTrainingSet training_set;
};

// The trust region's step size from Laplace estimates of the expected cost (gps/step_adjust.hpp):
//   previous  — the previous round's centre under the previous dynamics and cost,
//   predicted — the controller the previous trajectory step made, same dynamics and cost,
//   actual    — `centre`, this round's centre, under this round's dynamics and cost.
// Left as it is where an estimate is not finite.
void adapt_step_mult(const TrainConfig& base, const gps::LinearGaussianPolicy& centre, ConditionLearner* L) {
  const double previous = expected_total_cost(L->previous_dynamics, L->previous_policy, L->previous_cost);
  const double predicted = expected_total_cost(L->previous_dynamics, L->policy, L->previous_cost);
  const double actual = expected_total_cost(L->dynamics, centre, L->cost_now);
  if (std::isfinite(previous) && std::isfinite(predicted) && std::isfinite(actual)) {
    L->step_mult = gps::adjust_step_mult(L->step_mult, previous, predicted, actual, base.step).new_step_mult;
  }
}

// What every condition's sampling round shares (steps 1–2 of an iteration).
struct SamplingRoundContext {
  const CnnTrainConfig& config;
  const BlobView& view;                  // the blob this round samples: controllers and CNN
  const std::vector<float>& noise_chol;  // the CNN's exploration noise: lower Cholesky, row-major
  int iteration = 0;
  int horizon = 0;                       // T control steps
  TrustRegion trust_region = TrustRegion::kController;
  const TargetPositionBox* shift_box = nullptr;  // where cnn.shifted_states draws targets (null: off)
};

// Steps 1–2 of condition m's round: section II.C's sampling (ε-greedy or the controller's N
// samples) and the label-only CNN episodes, the perturbed states, the dynamics fit, the cost's
// quadratisation and, with the controller as the trust region's centre, the step size. Fills L's
// samples, dynamics, cost and replay window and out's statistics and timings, or out.error.
void sample_condition(const SamplingRoundContext& round, int m, sim::Plant& plant, ConditionLearner& L,
                      ConditionOutcome& out) {
  const CnnTrainConfig& config = round.config;
  const TrainConfig& base = config.base;
  const BlobView& view = round.view;
  const int T = round.horizon, N = base.samples_per_condition, itr = round.iteration;
  const CnnPolicyRuntime cnn_runtime(view);
  EpisodeStart start;
  start.condition = m;
  auto seed_of = [&](int s) { return episode_seed(base.seed, itr, m, s); };
  auto run_method = [&](SampleMethod method, bool noise, int s, KeptSample* k) {
    k->method = method;
    if (method == SampleMethod::kController) {
      k->rollout = run_tvlg_episode_observed(plant, view, start, static_cast<uint32_t>(m), noise, seed_of(s),
                                             &k->observations);
    } else {
      k->rollout = run_cnn_episode(plant, view, cnn_runtime, start, noise ? round.noise_chol : std::vector<float>{},
                                   seed_of(s), &k->observations);
    }
  };
  auto t0 = Clock::now();
  L.samples.clear();
  KeptSample ctrl, cnn_run;
  bool cnn_run_kept = false;
  run_method(SampleMethod::kController, false, 0, &ctrl);
  run_method(SampleMethod::kCnn, false, 1, &cnn_run);
  out.stats.controller_distance_cm = 100.0 * ctrl.rollout.final_metrics.placement_error_m;
  out.stats.cnn_distance_cm = 100.0 * cnn_run.rollout.final_metrics.placement_error_m;
  out.stats.cnn_success = cnn_run.rollout.final_metrics.success && cnn_run.rollout.finite;
  out.controller_images = ctrl.observations.images;
  out.cnn_images = cnn_run.observations.images;
  auto offsets_cm = [T](const Rollout& r) {
    std::vector<std::array<double, 3>> cm;
    for (int t = 0; t < T && t < static_cast<int>(r.offset_m.size()); ++t) {
      cm.push_back({100.0 * r.offset_m[t].x(), 100.0 * r.offset_m[t].y(), 100.0 * r.offset_m[t].z()});
    }
    return cm;
  };
  out.stats.controller_offset_cm = offsets_cm(ctrl.rollout);
  out.stats.cnn_offset_cm = offsets_cm(cnn_run.rollout);
  if (config.sampling.scheme == SamplingScheme::kEpsilonGreedy) {
    const double c_ctrl = trajectory_cost(L.cost, ctrl.rollout);
    const double c_cnn = cnn_run.rollout.finite ? trajectory_cost(L.cost, cnn_run.rollout) : NAN;
    const EpsilonGreedyPlan plan =
        plan_epsilon_greedy(c_ctrl, c_cnn, N, config.sampling.epsilon, seed_of(1 << 18));
    out.stats.main = plan.main;
    cnn_run_kept = plan.main == SampleMethod::kCnn;
    L.samples.push_back(cnn_run_kept ? std::move(cnn_run) : std::move(ctrl));
    for (size_t i = 0; i < plan.noisy.size(); ++i) {
      KeptSample k;
      run_method(plan.noisy[i], true, 2 + static_cast<int>(i), &k);
      L.samples.push_back(std::move(k));
    }
  } else {
    for (int s = 0; s < N; ++s) {
      KeptSample k;
      run_method(SampleMethod::kController, true, 2 + s, &k);
      L.samples.push_back(std::move(k));
    }
  }
  // The CNN's own episodes for the policy step only: the dropped noiseless run first.
  std::vector<KeptSample> label_only;
  for (int i = 0; i < config.sampling.label_runs; ++i) {
    KeptSample k;
    if (i == 0 && !cnn_run_kept) {
      k = std::move(cnn_run);
    } else {
      run_method(SampleMethod::kCnn, true, (1 << 16) + i, &k);
    }
    // A diverging CNN episode has nothing to teach: its states are not labelled.
    if (k.rollout.finite) label_only.push_back(std::move(k));
  }
  out.stats.label_only = static_cast<int>(label_only.size());
  gps::SampleBatch batch;
  for (const KeptSample& k : L.samples) {
    if (!k.rollout.finite) {
      out.error = "condition " + std::to_string(m) + ": a non-finite " + sample_method_name(k.method) + " sample";
      return;
    }
    out.stats.counts.add(k.method);
    batch.X.push_back(k.rollout.X);
    batch.U.push_back(k.rollout.U);
  }
  if (config.cnn.perturbed_states.per_step > 0) {
    auto perturb_all = [&](std::vector<KeptSample>& samples, int seed_offset) {
      for (size_t s = 0; s < samples.size(); ++s) {
        samples[s].perturbed = perturb_visited_states(plant, view.layout, samples[s].observations, T,
                                                      config.cnn.perturbed_states,
                                                      seed_of(seed_offset + static_cast<int>(s)));
      }
    };
    perturb_all(L.samples, 1 << 17);
    perturb_all(label_only, (1 << 17) + (1 << 12));
  }
  if (round.shift_box != nullptr && config.cnn.shifted_states.per_episode > 0) {
    const sim::Condition here = plant.condition(m);
    auto shift_all = [&](std::vector<KeptSample>& samples, int seed_offset) {
      for (size_t s = 0; s < samples.size(); ++s) {
        samples[s].shifted = shift_visited_states(plant, view.layout, samples[s].observations,
                                                  samples[s].rollout.X.topRows(T), T, *round.shift_box, here.target,
                                                  here.attitude_rad, config.cnn.shifted_states.per_episode,
                                                  seed_of(seed_offset + static_cast<int>(s)));
      }
    };
    shift_all(L.samples, 1 << 19);
    shift_all(label_only, (1 << 19) + (1 << 12));
    plant.reset(m, seed_of(1 << 19));  // the fixture back at condition m (cross_condition_states renders there)
  }
  out.seconds_sampling = seconds_since(t0);

  t0 = Clock::now();
  std::string failure =
      fit_condition_dynamics(base, batch, base.seed + 7919u * static_cast<uint64_t>(itr) + m, &L.prior, &L.dynamics);
  if (failure.empty()) failure = quadratise_condition_cost(L.cost, batch, &L.cost_now, &out.stats.mean_cost);
  if (!failure.empty()) {
    out.error = "condition " + std::to_string(m) + ": " + failure;
    return;
  }
  out.seconds_dynamics = seconds_since(t0);
  if (L.has_previous && round.trust_region == TrustRegion::kController) adapt_step_mult(base, L.policy, &L);
  L.sampled_policy = L.policy;
  L.sampled_controller = L.policy;
  L.replay.push_back(SamplingRound{L.samples, std::move(label_only)});
  while (static_cast<int>(L.replay.size()) > config.cnn.replay_iterations) L.replay.pop_front();
}

// The trajectory step (a) of condition m around the round's centre, falling back to the sampled
// controller where π̂ cannot be the centre, and holding the sampled controller where neither
// can bound the step. Fills L's new controller and out's KL, η and timing, or out.error.
void trajectory_step_of_condition(const TrainConfig& base, TrustRegion trust_region, int m, ConditionLearner& L,
                                  ConditionOutcome& out) {
  const auto t0 = Clock::now();
  gps::KlTrajOptResult opt;
  std::string failure = trajectory_step(base, trust_region, L, &opt);
  const bool outside_bound = opt.kl > (1.0 + base.traj_opt.kl_tolerance) * opt.kl_step;
  if ((!failure.empty() || outside_bound) && out.stats.centred_on_policy) {
    // No η gave a positive-definite backward pass around π̂, or none came within the
    // bound: π̂'s gains can make the fitted dynamics' closed loop diverge (an untrained
    // network's, or a regression's that reads the trajectory's progress as feedback),
    // and then the value function's round-off grows without bound at large η. This
    // round the condition is centred on its sampled controller instead.
    L.sampled_policy = L.sampled_controller;
    out.stats.centred_on_policy = false;
    failure = trajectory_step(base, TrustRegion::kController, L, &opt);
    if (failure.empty() && opt.kl > (1.0 + base.traj_opt.kl_tolerance) * opt.kl_step) {
      // Around the sampled controller no η came within the bound either: its own gains make
      // the fitted dynamics' closed loop diverge, so the backward pass loses positive
      // definiteness before η is large enough (measured: KL 6.4 nats against a bound of
      // 0.12, η at its maximum). A step the trust region cannot bound is not taken: the
      // condition keeps its sampled controller this round, with that controller's
      // precision as the policy step's Quu (the limit of the LQG step as η -> ∞).
      L.policy = L.sampled_controller;
      L.precision = L.sampled_controller.inv_pol_covar;
      opt.kl = 0.0;
      out.stats.step_held = true;
    }
  }
  if (!failure.empty()) {
    out.error = "condition " + std::to_string(m) + ": " + failure;
    return;
  }
  out.seconds_traj_opt += seconds_since(t0);
  out.stats.kl = opt.kl;
  out.stats.eta = opt.eta;
  out.stats.step_mult = L.step_mult;
}

// One iteration's target-position images (cnn.pose_regression): the arm where the kept samples
// went (condition m's at targets[m], for settings.arm_follows_target), the fixture anywhere in
// the box, `settings.images_per_iteration` of them appended to `pool`, which then keeps its
// newest `settings.pool`.
void add_pose_images(const std::vector<ConditionLearner>& learners, const std::vector<Eigen::Vector3d>& targets,
                     int T, int J, size_t image_bytes, const PoseRegressionSettings& settings, double attitude_rad,
                     uint64_t seed, const TargetPositionBox& box, sim::Plant& pose_plant,
                     cnn::PoseTrainingSet* pool) {
  const int n = pose_plant.dofs();
  std::vector<Eigen::VectorXd> arm_poses;
  ArmFollowing following;
  following.fraction = settings.arm_follows_target;
  for (size_t m = 0; m < learners.size(); ++m) {
    for (const KeptSample& k : learners[m].samples) {
      for (int t = 0; t < T; ++t) {
        const float* info = k.observations.joint_info.data() + static_cast<size_t>(t) * J;
        Eigen::VectorXd q(n);
        for (int j = 0; j < n; ++j) q[j] = info[j];
        arm_poses.push_back(q);
        following.pose_targets.push_back(targets[m]);
      }
    }
  }
  render_target_position_images(pose_plant, box, attitude_rad, arm_poses,
                                static_cast<size_t>(settings.images_per_iteration), seed, settings.object_offset,
                                pool, following);
  const size_t keep = static_cast<size_t>(settings.pool);
  if (pool->count > keep) {
    const size_t drop = pool->count - keep;
    pool->images.erase(pool->images.begin(), pool->images.begin() + static_cast<std::ptrdiff_t>(drop * image_bytes));
    pool->position.erase(pool->position.begin(),
                         pool->position.begin() + static_cast<std::ptrdiff_t>(drop * pool->outputs));
    pool->count = keep;
  }
}

// π̂ of one condition's samples: the network linearised by the configured method; `means`, the
// network's actions there, when the caller has them.
using PolicyLineariser = std::function<gps::Status(const ConditionObservations& observed,
                                                   const std::vector<Eigen::MatrixXd>* means,
                                                   gps::LinearGaussianPolicy* lin)>;

// Mirror descent (TrustRegion::kPolicy): each condition's trust region is centred on the network
// that sampled this round, linearised on its samples, except where its noiseless CNN run ended
// more than badmm.policy_centre_max_gap_cm farther from the target than the controller's. The
// step size adapts as the public GPS algorithm_mdgps does, with π̂ as this round's centre in
// adapt_step_mult: how much of the improvement the trajectory step promised the network
// delivered. One thread: the network is shared. Returns the first error, or "".
std::string centre_on_policy(const TrainConfig& base, const BadmmSettings& badmm, const PolicyLineariser& linearise,
                             int T, size_t image_bytes, size_t J, std::vector<ConditionLearner>& learners,
                             std::vector<ConditionOutcome>& outcomes) {
  std::string error;
  for (size_t m = 0; m < learners.size() && error.empty(); ++m) {
    ConditionLearner& L = learners[m];
    const CnnConditionIterationStats& noiseless = outcomes[m].stats;
    if (!(noiseless.cnn_distance_cm - noiseless.controller_distance_cm <= badmm.policy_centre_max_gap_cm)) {
      continue;  // centred on the sampled controller (policy_centre_max_gap_cm)
    }
    const ConditionObservations observed = condition_observations(L.samples, T, image_bytes, J);
    gps::LinearGaussianPolicy lin;
    const gps::Status st = linearise(observed, nullptr, &lin);
    if (st != gps::Status::kOk) {
      error = "condition " + std::to_string(m) + ": policy linearisation: " + gps::status_name(st);
      break;
    }
    if (L.has_previous) adapt_step_mult(base, lin, &L);
    L.sampled_policy = std::move(lin);
    outcomes[m].stats.centred_on_policy = true;
  }
  return error;
}

// The policy step's training set (eq. 11): every state the replay window holds, labelled by the
// new controllers, with its Quu as the weight.
struct PolicyStepSet {
  cnn::PolicyTrainingSet set;
  // Quu of every state as the controllers have it (before precision_weighting): the policy
  // covariance of the policy step is their mean's inverse.
  std::vector<float> controller_precisions;
  PolicyStepRecord record;  // where each state comes from (gpsplace train --dump)
  size_t fresh_count = 0;   // this round's visited states, which come first
};

// Builds round `itr`'s set: this round's visited states of every condition first (the dual
// step reads them by offset), then the older rounds of the replay window, the label-only CNN
// episodes, the perturbed states and the cross-condition states (rendered here, one thread:
// plants[b] holds condition b's fixture after its sampling round); then precision_weighting and
// late_step_weight. Returns "" or an error.
std::string build_policy_step_set(const CnnTrainConfig& config, const std::vector<ConditionLearner>& learners,
                                  const std::vector<std::unique_ptr<sim::Plant>>& plants,
                                  const cnn::CnnArchitecture& arch, const Eigen::VectorXd& max_increment, int itr,
                                  PolicyStepSet* out) {
  const TrainConfig& base = config.base;
  const int M = static_cast<int>(learners.size());
  const int T = plants[0]->horizon(), n = plants[0]->dofs();
  const int J = static_cast<int>(arch.joint_dim), dU = static_cast<int>(arch.action_dim);
  const size_t image_bytes = arch.image_bytes();
  cnn::PolicyTrainingSet& set = out->set;
  std::vector<float>& controller_precisions = out->controller_precisions;
  // The weight of state t's Quu under cnn.precision_weighting.
  auto precision_scale = [&](const ConditionLearner& L, int t) {
    switch (config.cnn.precision_weighting) {
      case PrecisionWeighting::kController: return 1.0;
      case PrecisionWeighting::kTaskCurvature: return L.eta + L.terms.policy_weight(t);
      case PrecisionWeighting::kUnitTrace: return static_cast<double>(dU) / L.precision[t].trace();
      case PrecisionWeighting::kIsotropic: return 1.0;  // Quu as is: made s·I once the set is built
    }
    return 1.0;
  };
  PolicyStepRecord& record = out->record;
  record.iteration = itr;
  record.image_shape = {arch.image_height, arch.image_width, arch.image_channels};
  // One state of condition m's sample s at time step t, labelled by the new controller.
  // `action_map` (shifted states): the label is A times the target at x, clamped again.
  auto add_state = [&](int m, int s, int t, int round, bool perturbed, const Eigen::VectorXd& x,
                       const uint8_t* image, const float* joint_info, const Eigen::MatrixXd* action_map = nullptr) {
    const ConditionLearner& L = learners[m];
    record.condition.push_back(m);
    record.sample.push_back(s);
    record.time_step.push_back(t);
    record.round.push_back(round);
    record.perturbed.push_back(perturbed ? 1 : 0);
    const Eigen::VectorXd mu = L.policy.K[t] * x + L.policy.k[t];
    Eigen::VectorXd target = executable_policy_target(mu, L.precision[t], L.terms.lambda_mean[t],
                                                      L.terms.policy_weight(t), max_increment);
    if (action_map != nullptr) target = ((*action_map) * target).cwiseMax(-max_increment).cwiseMin(max_increment);
    set.images.insert(set.images.end(), image, image + image_bytes);
    set.joint_info.insert(set.joint_info.end(), joint_info, joint_info + J);
    for (int i = 0; i < dU; ++i) set.target_action.push_back(static_cast<float>(target(i)));
    for (int i = 0; i < dU; ++i)
      for (int j = 0; j < dU; ++j) {
        set.precision.push_back(static_cast<float>(precision_scale(L, t) * L.precision[t](i, j)));
        controller_precisions.push_back(static_cast<float>(L.precision[t](i, j)));
      }
    ++set.count;
  };
  // `first_index`: the sample index of samples[0] in the record (label-only episodes are
  // numbered after the kept ones of their round).
  auto add_samples = [&](int m, int round, const std::vector<KeptSample>& samples, size_t first_index) {
    for (size_t s = 0; s < samples.size(); ++s) {
      const KeptSample& k = samples[s];
      for (int t = 0; t < T; ++t) {
        add_state(m, static_cast<int>(first_index + s), t, round, false, k.rollout.X.row(t).transpose(),
                  k.observations.images.data() + t * image_bytes, k.observations.joint_info.data() + t * J);
      }
    }
  };
  auto add_perturbed = [&](int m, int round, const std::vector<KeptSample>& samples, size_t first_index) {
    for (size_t s = 0; s < samples.size(); ++s) {
      const PerturbedStates& p = samples[s].perturbed;
      for (size_t i = 0; i < p.count(); ++i) {
        add_state(m, static_cast<int>(first_index + s), p.time_step[i], round, true,
                  p.X.row(static_cast<Eigen::Index>(i)).transpose(), p.observations.images.data() + i * image_bytes,
                  p.observations.joint_info.data() + i * J);
      }
    }
  };
  auto add_shifted = [&](int m, int round, const std::vector<KeptSample>& samples, size_t first_index) {
    for (size_t s = 0; s < samples.size(); ++s) {
      const ShiftedStates& sh = samples[s].shifted;
      for (size_t i = 0; i < sh.count(); ++i) {
        add_state(m, static_cast<int>(first_index + s), sh.time_step[i], round, true,
                  sh.source_X.row(static_cast<Eigen::Index>(i)).transpose(), sh.observations.images.data() + i * image_bytes,
                  sh.observations.joint_info.data() + i * J, &sh.action_map[i]);
      }
    }
  };
  auto round_age = [](const ConditionLearner& L, size_t r) { return static_cast<int>(L.replay.size() - 1 - r); };
  for (int m = 0; m < M; ++m) add_samples(m, 0, learners[m].samples, 0);
  out->fresh_count = set.count;
  for (int m = 0; m < M; ++m) {
    const ConditionLearner& L = learners[m];
    for (size_t r = 0; r + 1 < L.replay.size(); ++r) add_samples(m, round_age(L, r), L.replay[r].kept, 0);
  }
  // The CNN's own episodes (sampling.label_runs), visited states, all rounds.
  for (int m = 0; m < M; ++m) {
    const ConditionLearner& L = learners[m];
    for (size_t r = 0; r < L.replay.size(); ++r) {
      add_samples(m, round_age(L, r), L.replay[r].label_only, L.replay[r].kept.size());
    }
  }
  // The simulator's states after every visited one (the dual step reads only the visited).
  for (int m = 0; m < M; ++m) {
    const ConditionLearner& L = learners[m];
    for (size_t r = 0; r < L.replay.size(); ++r) {
      add_perturbed(m, round_age(L, r), L.replay[r].kept, 0);
      add_perturbed(m, round_age(L, r), L.replay[r].label_only, L.replay[r].kept.size());
    }
  }
  // The visited states carried to other targets (cnn.shifted_states).
  for (int m = 0; m < M; ++m) {
    const ConditionLearner& L = learners[m];
    for (size_t r = 0; r < L.replay.size(); ++r) {
      add_shifted(m, round_age(L, r), L.replay[r].kept, 0);
      add_shifted(m, round_age(L, r), L.replay[r].label_only, L.replay[r].kept.size());
    }
  }
  // Cross-condition states (CnnTrainingSettings::cross_condition_states): condition a's
  // visited states in condition b's scene, labelled by b's controller. Rendered here, one
  // thread: plants[b] holds condition b's fixture after its sampling round.
  if (config.cnn.cross_condition_states > 0 && M > 1) {
    std::mt19937_64 draw(episode_seed(base.seed, itr, M, 1 << 20));
    sim::Image cross_image;
    std::vector<int> others;
    Eigen::VectorXd q(n);
    for (int a = 0; a < M; ++a) {
      const std::vector<KeptSample>& kept = learners[a].samples;
      for (size_t s = 0; s < kept.size(); ++s) {
        for (int t = 0; t < T; ++t) {
          others.clear();
          for (int b = 0; b < M; ++b)
            if (b != a) others.push_back(b);
          std::shuffle(others.begin(), others.end(), draw);
          const size_t count = std::min(others.size(), static_cast<size_t>(config.cnn.cross_condition_states));
          const Eigen::VectorXd x = kept[s].rollout.X.row(t).transpose();
          q = x.head(n);
          for (size_t c = 0; c < count; ++c) {
            plants[static_cast<size_t>(others[c])]->render_at(q, cross_image);
            add_state(others[c], static_cast<int>(s), t, 0, true, x, cross_image.rgb.data(),
                      kept[s].observations.joint_info.data() + static_cast<size_t>(t) * J);
          }
        }
      }
    }
  }
  if (config.cnn.precision_weighting == PrecisionWeighting::kIsotropic) {
    cnn::make_precisions_isotropic(&set, static_cast<size_t>(dU));
  }
  if (config.cnn.late_step_weight != 1.0 &&
      !cnn::ramp_precisions_over_time(&set, record.time_step, T, config.cnn.late_step_weight,
                                      static_cast<size_t>(dU))) {
    return "internal: the policy step's time steps do not match its training set";
  }
  return "";
}

// One network quantised to int8 after training (post-training quantisation): calibrated on a
// spread of cnn.calibration_samples observations of `set`, the policy step that trained it, with
// the config's quantisation options; `blob` holds it with `controllers`, or is empty and `error`
// says why. The exported int8 blob and NetworkSelection::kBestFloatAndInt8Runs's candidates are
// both made here, so a candidate's int8 runs are those of the blob it would export.
struct Int8Quantisation {
  std::vector<uint8_t> blob;
  cnn::CnnFloatWeights deployable;  // the float weights with the normalisation folded in
  cnn::CnnInt8Model model;
  cnn::QuantisationOptions options;
  cnn::QuantisationAwareTuningReport tuning;  // steps 0 without cnn.int8_tuning
  double tuning_seconds = 0.0;
  std::vector<Int8TuningCandidate> tuning_candidates;  // selection: training_runs
  std::vector<uint8_t> calibration_images;
  std::vector<float> calibration_joints;
  size_t calibration_count = 0;
  std::string error;
};

// An int8 model's policy blob: its CNN section with `controllers` and the normalisation; empty
// with *error set where it cannot be exported.
std::vector<uint8_t> int8_policy_blob(const cnn::CnnInt8Model& model, const cnn::ObservationNormalisation& normalisation,
                                      const std::vector<gps::LinearGaussianPolicy>& controllers, int T,
                                      const DeploymentInfo& info, std::string* error) {
  const std::vector<uint8_t> section = cnn::export_cnn_section_int8(model, error);
  if (section.empty()) return {};
  try {
    return cnn_policy_blob(export_controller_blob(controllers, T, info), section,
                           cnn::export_observation_normalisation_section(normalisation));
  } catch (const std::exception& e) {
    *error = e.what();
  }
  return {};
}

// An int8 blob's noiseless runs at the training conditions and at the selection targets (empty
// where there are none).
struct Int8BlobRecord {
  NoiselessRuns at_conditions, at_targets;
};

// Runs an int8 blob noiselessly where cnn.int8_tuning.selection: training_runs judges it (empty
// with smallest_gap; quantise_network then exports the smallest gap's weights).
using Int8BlobRuns = std::function<Int8BlobRecord(const std::vector<uint8_t>& blob)>;

Int8Quantisation quantise_network(const CnnTrainConfig& config, const cnn::CnnFloatWeights& weights,
                                  const cnn::ObservationNormalisation& normalisation, const cnn::PolicyTrainingSet& set,
                                  const std::vector<gps::LinearGaussianPolicy>& controllers,
                                  const cnn::CnnArchitecture& arch, int T, const DeploymentInfo& info,
                                  const Int8BlobRuns& runs_of) {
  Int8Quantisation q;
  if (set.count == 0) {
    q.error = "no samples to calibrate the int8 model on";
    return q;
  }
  const size_t image_bytes = arch.image_bytes();
  const size_t J = arch.joint_dim;
  const size_t want = std::min<size_t>(set.count, static_cast<size_t>(config.cnn.calibration_samples));
  q.calibration_count = want;
  for (size_t i = 0; i < want; ++i) {
    const size_t s = i * set.count / want;
    q.calibration_images.insert(q.calibration_images.end(), set.images.begin() + s * image_bytes,
                                set.images.begin() + (s + 1) * image_bytes);
    q.calibration_joints.insert(q.calibration_joints.end(), set.joint_info.begin() + s * J,
                                set.joint_info.begin() + (s + 1) * J);
  }
  q.deployable = cnn::deployable_weights(weights, normalisation);
  q.options.joint_range_coverage = config.cnn.calibration_joint_coverage;
  q.options.fc2_channel_scales = config.cnn.calibration_fc2_channel_scales;
  q.options.head_bits = static_cast<uint32_t>(config.cnn.int8_head_bits);
  if (!cnn::quantise_cnn(q.deployable, normalisation, q.calibration_images.data(), q.calibration_joints.data(), want,
                         &q.model, &q.error, q.options)) {
    return q;
  }
  if (config.cnn.int8_tuning_steps > 0) {
    // Tuned on the whole set against the untuned network's actions, on the grids just
    // calibrated; then quantised again on those grids, the weight scales the tuned weights' own.
    cnn::QuantisationAwareTuningConfig tuning;
    tuning.steps = static_cast<size_t>(config.cnn.int8_tuning_steps);
    tuning.learning_rate = config.cnn.int8_tuning_learning_rate;
    tuning.batch_size = static_cast<size_t>(config.cnn.int8_tuning_batch_size);
    tuning.check_every = static_cast<size_t>(config.cnn.int8_tuning_check_every);
    tuning.seed = config.cnn.seed;
    const bool by_runs = config.cnn.int8_tuning_by_training_runs && runs_of;
    const auto start = std::chrono::steady_clock::now();
    cnn::CnnFloatWeights tuned;
    std::vector<cnn::TuningCheckpoint> checkpoints;
    if (cnn::tune_for_quantisation(q.deployable, q.model, normalisation, set.images.data(), set.joint_info.data(),
                                   set.count, tuning, &tuned, &q.tuning, &q.error,
                                   by_runs ? &checkpoints : nullptr) != cnn::TuningStatus::kOk) {
      return q;
    }
    cnn::TensorQuantisation grids[kCnnQuantTensorCount];
    std::copy(std::begin(q.model.tensors), std::end(q.model.tensors), grids);
    cnn::QuantisationOptions on_grids = q.options;
    on_grids.activation_grids = grids;
    if (!by_runs) {
      if (!cnn::quantise_cnn(tuned, normalisation, q.calibration_images.data(), q.calibration_joints.data(), want,
                             &q.model, &q.error, on_grids)) {
        return q;
      }
    } else {
      // Every checked set on the same grids (the untuned one is the calibrated model itself),
      // run in int8; best_int8_tuning_candidate chooses.
      std::vector<cnn::CnnInt8Model> models(checkpoints.size(), q.model);
      for (size_t i = 0; i < checkpoints.size(); ++i) {
        const cnn::TuningCheckpoint& c = checkpoints[i];
        if (c.step > 0 && !cnn::quantise_cnn(c.weights, normalisation, q.calibration_images.data(),
                                             q.calibration_joints.data(), want, &models[i], &q.error, on_grids)) {
          return q;
        }
        std::vector<uint8_t> blob = int8_policy_blob(models[i], normalisation, controllers, T, info, &q.error);
        if (blob.empty()) return q;
        Int8BlobRecord runs = runs_of(blob);
        const TrainingRunsRecord counted = training_runs_record(std::move(runs.at_conditions), {},
                                                                std::move(runs.at_targets), {});
        Int8TuningCandidate record;
        record.step = c.step;
        record.rms_gap_rad = std::sqrt(c.mean_squared_gap);
        record.placed = counted.successes;
        record.placed_at_conditions = counted.vertex_successes;
        record.runs = counted.runs;
        record.mean_distance_cm = counted.mean_distance_cm;
        record.blob = std::move(blob);
        q.tuning_candidates.push_back(std::move(record));
      }
      const size_t best = best_int8_tuning_candidate(q.tuning_candidates, config.cnn.selection_vertices_first);
      q.model = std::move(models[best]);
      q.tuning.best_step = checkpoints[best].step;
      q.tuning.final_mean_squared_gap = checkpoints[best].mean_squared_gap;
    }
    q.tuning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  q.blob = int8_policy_blob(q.model, normalisation, controllers, T, info, &q.error);
  return q;
}

// The int8 blob (result->blob_int8) of the deployed network (quantise_network) and the int8
// network's action error on the whole set that trained it. Fills result->int8_error instead
// where it cannot, and skips quantisation after a training error.
void export_int8_blob(const CnnTrainConfig& config, const cnn::CnnFloatWeights& deployed_weights,
                      const cnn::ObservationNormalisation& deployed_normalisation,
                      const cnn::PolicyTrainingSet& deployed_set,
                      const std::vector<gps::LinearGaussianPolicy>& deployed_controllers,
                      const cnn::CnnArchitecture& arch, int T, const DeploymentInfo& info,
                      const Int8BlobRuns& runs_of, CnnTrainResult* result) {
  if (!result->error.empty()) {
    result->int8_error = "not quantised: training stopped with an error";
    return;
  }
  const Int8Quantisation q = quantise_network(config, deployed_weights, deployed_normalisation, deployed_set,
                                              deployed_controllers, arch, T, info, runs_of);
  result->blob_int8 = q.blob;
  result->int8_error = q.error;
  if (q.blob.empty()) return;
  result->int8_tuning = q.tuning;
  result->int8_tuning_seconds = q.tuning_seconds;
  result->int8_tuning_candidates = q.tuning_candidates;
  result->int8_action_error = cnn::int8_action_error(q.deployable, q.model, deployed_normalisation,
                                                    deployed_set.images.data(), deployed_set.joint_info.data(),
                                                    deployed_set.count);
  const cnn::QuantisationOptions& o = q.options;
  cnn::CnnInt8Model minmax;
  std::string minmax_error;
  if ((o.joint_range_coverage < 1.0 || o.fc2_channel_scales || o.head_bits != 8) &&
      cnn::quantise_cnn(q.deployable, deployed_normalisation, q.calibration_images.data(), q.calibration_joints.data(),
                        q.calibration_count, &minmax, &minmax_error)) {
    result->int8_action_error_minmax =
        cnn::int8_action_error(q.deployable, minmax, deployed_normalisation, deployed_set.images.data(),
                               deployed_set.joint_info.data(), deployed_set.count);
  }
}

// The policy step's settings (eq. 11, Adam) from the config; `pose_outputs` > 0 adds the
// target-position term with that many labels (cnn.pose_regression).
cnn::PolicyTrainerConfig policy_trainer_config(const CnnTrainingSettings& cnn_settings, size_t pose_outputs) {
  cnn::PolicyTrainerConfig c;
  c.learning_rate = cnn_settings.learning_rate;
  c.final_learning_rate = cnn_settings.final_learning_rate;
  c.weight_decay = cnn_settings.weight_decay;
  c.batch_size = static_cast<size_t>(cnn_settings.batch_size);
  c.iterations = static_cast<size_t>(cnn_settings.train_steps);
  c.head_iterations = static_cast<size_t>(cnn_settings.head_train_steps);
  c.head_batch_size = static_cast<size_t>(cnn_settings.head_batch_size);
  c.seed = cnn_settings.seed;
  if (pose_outputs > 0) {
    c.pose_outputs = pose_outputs;
    c.pose_weight = cnn_settings.pose_regression.weight;
  }
  return c;
}

}  // namespace

CnnTrainResult train_cnn_badmm(const CnnTrainConfig& config, const CnnTrainCallbacks& callbacks) {
  const TrainConfig& base = config.base;
  const DeploymentInfo info = deployment_info(base);
  const int M = static_cast<int>(info.condition_targets.size());
  const int workers = std::max(1, std::min(base.threads, M));
  std::vector<std::unique_ptr<sim::Plant>> plants;
  for (int m = 0; m < M; ++m) plants.push_back(std::make_unique<sim::Plant>(base.plant, base.task));
  const int T = plants[0]->horizon();
  const int n = plants[0]->dofs();
  const int P = static_cast<int>(info.point_offsets.size());
  const int dX = 2 * n + 6 * P;
  const int dU = n;
  cnn::CnnArchitecture arch = config.cnn.architecture;
  // J: what the network reads of x ([q; qd] or all of it), and the step's phase last with
  // cnn.phase_input (cnn_section.hpp).
  const int J_x = config.cnn.robot_input == CnnRobotInput::kJoints ? 2 * n : dX;
  arch.joint_dim = static_cast<uint32_t>(J_x + (config.cnn.phase_input ? 1 : 0));
  if (static_cast<int>(arch.action_dim) != dU) {
    throw ConfigError(base.source_file + ": the CNN's action size must be n for this arm");
  }
  const int J = static_cast<int>(arch.joint_dim);
  const size_t image_bytes = arch.image_bytes();

  std::vector<ConditionLearner> learners(M);
  for (int m = 0; m < M; ++m) {
    ConditionLearner& L = learners[m];
    L.cost = condition_cost_config(base, info, m, T);
    L.prior = gps::make_dynamics_prior(base.prior, dX, dU);
    L.step_mult = base.initial_step_mult;
    L.policy = initial_condition_controller(base, info, *plants[m], m);
    L.terms = make_badmm_terms(T + 1, dX, dU, T, config.badmm.dual.initial_weight);
  }

  // Target-position images (cnn.pose_regression): a plant of their own (each image resets it to
  // a new target), the box of the training targets, a held-out set rendered once.
  const PoseRegressionSettings& pose_settings = config.cnn.pose_regression;
  const bool pose_on = pose_settings.images_per_iteration > 0;
  std::unique_ptr<sim::Plant> pose_plant;
  TargetPositionBox pose_box;
  cnn::PoseTrainingSet pose_pool, pose_holdout;
  double pose_cm_per_unit = 0.0;
  if (pose_on) {
    std::vector<Eigen::Vector3d> targets;
    for (int m = 0; m < M; ++m) targets.push_back(plants[0]->condition(m).target);
    pose_box = target_position_box(targets, pose_settings.margin);
    if (pose_box.outputs() == 0) {
      throw ConfigError(base.source_file + ": key 'cnn.pose_regression': the training targets do not differ");
    }
    pose_cm_per_unit = 100.0 * pose_box.unit_m();
    pose_plant = std::make_unique<sim::Plant>(base.plant, base.task);
    if (pose_settings.holdout > 0) {
      const TargetPositionBox inside = target_position_box(targets, 0.0);  // held out: within the box
      render_target_position_images(*pose_plant, inside, plants[0]->condition(0).attitude_rad,
                                    {pose_plant->start_pose()}, static_cast<size_t>(pose_settings.holdout),
                                    base.seed * 1000003u + 17u, pose_settings.object_offset, &pose_holdout);
    }
  }
  // Where cnn.shifted_states carries the episodes: the training targets' box, widened.
  const bool shift_on = config.cnn.shifted_states.per_episode > 0;
  TargetPositionBox shift_box;
  if (shift_on) {
    std::vector<Eigen::Vector3d> targets;
    for (int m = 0; m < M; ++m) targets.push_back(plants[0]->condition(m).target);
    shift_box = target_position_box(targets, config.cnn.shifted_states.margin);
    if (shift_box.outputs() == 0) {
      throw ConfigError(base.source_file + ": key 'cnn.shifted_states': the training targets do not differ");
    }
  }
  const bool target_relative = config.cnn.robot_input == CnnRobotInput::kTargetRelative;
  if (target_relative) arch.target_outputs = static_cast<uint32_t>(pose_box.outputs());
  cnn::CnnPolicyNet net(arch, config.cnn.seed);
  cnn::ObservationNormalisation identity = cnn::identity_normalisation(arch);
  identity.phase_input = config.cnn.phase_input;
  net.set_normalisation(identity);
  if (arch.soft_argmax) {
    cnn::CnnFloatWeights start = net.weights();
    start.softmax_gain = {static_cast<float>(config.cnn.softmax_gain)};
    if (!net.set_weights(start)) {  // the config's range keeps beta finite and > 0
      CnnTrainResult failed;
      failed.error = "cnn.softmax_gain: cannot start the network at beta = " + std::to_string(config.cnn.softmax_gain);
      return failed;
    }
  }
  if (target_relative) {
    pose_plant->reset_to_target(pose_box.centre, plants[0]->condition(0).attitude_rad, base.seed);
    cnn::CnnFloatWeights start = net.weights();
    if (J_x != dX || !set_target_points(pose_box, pose_plant->target_points(), 2 * n, &start) || !net.set_weights(start)) {
      throw std::runtime_error("internal: the target estimate's constants do not fit the network");
    }
  }
  if (config.cnn.unread_robot_inputs != UnreadRobotInputs::kNone) {
    const std::vector<bool> mask = unread_robot_input_mask(config.cnn.unread_robot_inputs, n, J);
    if (!net.set_unread_robot_inputs(mask)) throw std::runtime_error("internal: the robot input mask does not fit");
  }
  const size_t pose_outputs =
      pose_on ? target_position_outputs(pose_box, pose_settings.object_offset, pose_plant->object_points_in_flange().size())
              : 0;
  cnn::PolicyTrainer trainer(&net, policy_trainer_config(config.cnn, pose_outputs));
  // π̂ of one condition's samples by the configured method (the policy covariance as it stands).
  Eigen::MatrixXd policy_covariance = Eigen::MatrixXd::Identity(dU, dU) * base.init.var;
  // `means`: the network's actions there when the caller has them (the regression reads them).
  auto linearise_policy = [&](const ConditionObservations& observed, const std::vector<Eigen::MatrixXd>* means,
                              gps::LinearGaussianPolicy* lin) {
    if (config.badmm.linearisation_method == PolicyLinearisationMethod::kNetworkJacobian) {
      return fit_policy_jacobian_linearisation(net, observed, J_x, policy_covariance, T + 1, lin);
    }
    return fit_policy_linearisation(observed.X, means != nullptr ? *means : network_means(net, observed, dU),
                                    policy_covariance, config.badmm.linearisation, T + 1, lin);
  };
  // policy_covariance above is the CNN's exploration covariance until the first policy step:
  // the initial controllers'.

  auto controllers = [&] {
    std::vector<gps::LinearGaussianPolicy> c(M);
    for (int m = 0; m < M; ++m) c[m] = learners[m].policy;
    return c;
  };
  CnnTrainResult result;
  result.blob = cnn_blob_of(controllers(), T, info, net);
  int trajectories = 0;
  cnn::PolicyTrainingSet last_set;  // for the int8 calibration
  const bool select_best = config.cnn.network_selection == NetworkSelection::kBestTrainingRuns ||
                           config.cnn.network_selection == NetworkSelection::kBestFloatAndInt8Runs;
  NetworkCandidate best;            // select_best: the best earlier network so far
  // NetworkSelection::kWeightAverage: the raw weights after the last policy steps, oldest first.
  std::vector<cnn::CnnFloatWeights> recent_networks;

  // A blob's CNN, noiseless, on every training condition, as the sampling rounds run it (episode
  // seeds of `seed_iteration`, though noiseless runs draw none), or at `targets` on their own
  // plant: distance (cm) per episode and the runs that placed the object. A blob that does not
  // load runs nowhere.
  std::vector<Eigen::Vector3d> selection_targets;  // cnn.selection_targets (select_best only)
  std::unique_ptr<sim::Plant> selection_plant;
  auto noiseless_runs = [&](const std::vector<uint8_t>& blob, int seed_iteration,
                            const std::vector<Eigen::Vector3d>* targets) {
    NoiselessRuns runs;
    ValidatedBlob loaded;
    load_blob_bytes(blob, &loaded);
    if (loaded.status != Status::kOk) return runs;
    const CnnPolicyRuntime runtime(loaded.view);
    const int episodes = targets != nullptr ? static_cast<int>(targets->size()) : M;
    for (int e = 0; e < episodes; ++e) {
      EpisodeStart start;
      start.condition = targets != nullptr ? -1 : e;
      if (targets != nullptr) {
        start.has_target = true;
        start.target = (*targets)[static_cast<size_t>(e)];
        start.attitude_rad = plants[0]->condition(0).attitude_rad;
      }
      sim::Plant& plant = targets != nullptr ? *selection_plant : *plants[static_cast<size_t>(e)];
      const Rollout r = run_cnn_episode(plant, loaded.view, runtime, start, {},
                                        episode_seed(base.seed, seed_iteration, e, 0), nullptr);
      runs.distance_cm.push_back(100.0 * r.final_metrics.placement_error_m);
      runs.placed.push_back(r.final_metrics.success && r.finite);
      runs.successes += runs.placed.back() ? 1 : 0;
    }
    return runs;
  };
  const bool select_with_int8 = config.cnn.network_selection == NetworkSelection::kBestFloatAndInt8Runs;
  if (select_best && config.cnn.selection_targets > 0) {
    std::vector<Eigen::Vector3d> targets;
    for (int m = 0; m < M; ++m) targets.push_back(plants[0]->condition(m).target);
    const TargetPositionBox box = target_position_box(targets, 0.0);
    if (box.outputs() == 0) {
      throw ConfigError(base.source_file + ": key 'cnn.selection_targets': the training targets do not differ");
    }
    std::mt19937_64 draw(base.seed * 1000003u + 29u);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int k = 0; k < config.cnn.selection_targets; ++k) {
      Eigen::Vector3d t = box.centre;
      for (int axis : box.axes) t[axis] += box.half_range[axis] * unit(draw);
      selection_targets.push_back(t);
    }
    selection_plant = std::make_unique<sim::Plant>(base.plant, base.task);
  }
  // cnn.int8_tuning.selection: training_runs judges each checked set of weights by its int8
  // blob's noiseless runs at the training conditions and the selection targets, one list.
  Int8BlobRuns int8_runs_of;
  if (config.cnn.int8_tuning_steps > 0 && config.cnn.int8_tuning_by_training_runs) {
    int8_runs_of = [&](const std::vector<uint8_t>& blob) {
      Int8BlobRecord runs;
      runs.at_conditions = noiseless_runs(blob, base.iterations, nullptr);
      if (!selection_targets.empty()) runs.at_targets = noiseless_runs(blob, base.iterations, &selection_targets);
      return runs;
    };
  }
  // The record of the network `net` holds (trained on `set`, its blob `float_blob` with
  // controllers `c`), given its float runs at the vertices: its int8 form quantised and run
  // (select_with_int8; nothing runs where it cannot be quantised, and the record then has fewer
  // placements than any network that could), and both at the selection targets.
  auto candidate_record = [&](const std::vector<uint8_t>& float_blob, NoiselessRuns float_vertices,
                              const cnn::PolicyTrainingSet& set, const std::vector<gps::LinearGaussianPolicy>& c,
                              int seed_iteration) {
    NoiselessRuns int8_vertices, float_targets, int8_targets;
    const bool targets_on = !selection_targets.empty();
    if (select_with_int8) {
      const Int8Quantisation q =
          quantise_network(config, net.weights(), net.normalisation(), set, c, arch, T, info, int8_runs_of);
      if (!q.blob.empty()) {
        int8_vertices = noiseless_runs(q.blob, seed_iteration, nullptr);
        if (targets_on) int8_targets = noiseless_runs(q.blob, seed_iteration, &selection_targets);
      }
    }
    if (targets_on) float_targets = noiseless_runs(float_blob, seed_iteration, &selection_targets);
    return training_runs_record(std::move(float_vertices), std::move(int8_vertices), std::move(float_targets),
                                std::move(int8_targets));
  };

  for (int itr = 0; itr < base.iterations; ++itr) {
    if (callbacks.should_stop && callbacks.should_stop()) {
      result.stopped_early = true;
      break;
    }
    const auto wall_start = Clock::now();
    const std::vector<uint8_t> blob_bytes = result.blob;
    ValidatedBlob loaded;
    load_blob_bytes(blob_bytes, &loaded);
    if (loaded.status != Status::kOk) {
      result.error = "iteration " + std::to_string(itr) + ": exported blob rejected: " +
                     describe_blob_error(loaded.error);
      break;
    }
    const BlobView& view = loaded.view;
    const std::vector<float> noise_chol = lower_cholesky_rowmajor(policy_covariance);
    const TrustRegion trust_region = trust_region_of_round(config.badmm, itr);

    // ---- 1–2: sampling, dynamics, cost, step size, per condition in parallel.
    std::vector<ConditionOutcome> outcomes(M);
    const SamplingRoundContext sampling_round{config, view, noise_chol, itr, T, trust_region,
                                              shift_on ? &shift_box : nullptr};
    auto run_condition = [&](int m) { sample_condition(sampling_round, m, *plants[m], learners[m], outcomes[m]); };
    auto parallel = [&](const std::function<void(int)>& body) {
      std::vector<std::thread> pool;
      for (int w = 0; w < workers; ++w) {
        pool.emplace_back([&, w] {
          for (int m = w; m < M; m += workers) {
            try {
              body(m);
            } catch (const std::exception& e) {
              outcomes[m].error = "condition " + std::to_string(m) + ": " + e.what();
            }
          }
        });
      }
      for (auto& th : pool) th.join();
    };
    auto first_error = [&]() -> std::string {
      for (int m = 0; m < M; ++m)
        if (!outcomes[m].error.empty()) return outcomes[m].error;
      return "";
    };
    parallel(run_condition);
    std::string error = first_error();
    TrainingRunsRecord round_record;  // select_best: this round's sampling network's
    if (select_best && itr > 0 && error.empty()) {
      // This round's noiseless CNN runs are those of the network in blob_bytes, which the
      // previous iteration's policy step trained on last_set.
      NoiselessRuns float_vertices;
      for (const ConditionOutcome& o : outcomes) {
        float_vertices.distance_cm.push_back(o.stats.cnn_distance_cm);
        float_vertices.placed.push_back(o.stats.cnn_success);
        float_vertices.successes += o.stats.cnn_success ? 1 : 0;
      }
      const auto t0 = Clock::now();
      TrainingRunsRecord record = candidate_record(blob_bytes, std::move(float_vertices), last_set, controllers(), itr);
      outcomes[0].seconds_sampling += seconds_since(t0);
      for (size_t m = 0; m < record.int8_vertices.distance_cm.size(); ++m) {
        outcomes[m].stats.cnn_int8_distance_cm = record.int8_vertices.distance_cm[m];
        outcomes[m].stats.cnn_int8_success = record.int8_vertices.placed[m];
      }
      round_record = record;
      if (best.iteration < 0 || better_training_runs(record, best.record, config.cnn.selection_vertices_first)) {
        best.iteration = itr - 1;
        best.record = std::move(record);
        best.blob = blob_bytes;
        best.controllers = controllers();
        best.weights = net.weights();
        best.normalisation = net.normalisation();
        best.training_set = last_set;
      }
    }
    double seconds_centres = 0.0;  // π̂ as the trust regions' centres, counted as dynamics
    if (trust_region == TrustRegion::kPolicy && error.empty()) {
      const auto t0 = Clock::now();
      error = centre_on_policy(base, config.badmm, linearise_policy, T, image_bytes, static_cast<size_t>(J), learners,
                               outcomes);
      seconds_centres = seconds_since(t0);
    }
    // The sampling network's target estimate along its noiseless runs and the controllers' (cm
    // per axis, RMS, on each step's image): does the estimate hold with the peg over or in the
    // hole?
    if (pose_on && !pose_settings.object_offset && error.empty()) {
      for (int m = 0; m < M; ++m) {
        const std::vector<float> label = normalised_target_position(pose_box, plants[m]->condition(m).target);
        auto estimates_cm = [&](const std::vector<uint8_t>& images) {
          std::vector<double> cm;
          for (size_t at = 0; at + image_bytes <= images.size(); at += image_bytes) {
            const auto first = images.begin() + static_cast<std::ptrdiff_t>(at);
            const cnn::PoseTrainingSet one{
                1, label.size(), std::vector<uint8_t>(first, first + static_cast<std::ptrdiff_t>(image_bytes)), label};
            cm.push_back(pose_cm_per_unit * trainer.pose_rms(one));
          }
          return cm;
        };
        CnnConditionIterationStats& c = outcomes[m].stats;
        c.controller_estimate_cm = estimates_cm(outcomes[m].controller_images);
        c.cnn_estimate_cm = estimates_cm(outcomes[m].cnn_images);
        if (!c.controller_estimate_cm.empty()) c.controller_last_estimate_cm = c.controller_estimate_cm.back();
        if (!c.cnn_estimate_cm.empty()) c.cnn_last_estimate_cm = c.cnn_estimate_cm.back();
      }
    }
    double seconds_pose_images = 0.0;  // counted as sampling: rendering, like the perturbed states
    if (pose_on && error.empty()) {
      const auto t0 = Clock::now();
      std::vector<Eigen::Vector3d> targets;
      for (int m = 0; m < M; ++m) targets.push_back(plants[m]->condition(m).target);
      add_pose_images(learners, targets, T, J, image_bytes, pose_settings, plants[0]->condition(0).attitude_rad,
                      episode_seed(base.seed, itr, M, 1 << 19), pose_box, *pose_plant, &pose_pool);
      seconds_pose_images = seconds_since(t0);
    }

    CnnIterationStats stats;
    stats.iteration = itr;
    if (!round_record.float_vertices.distance_cm.empty()) {
      stats.selection_record_placed = round_record.successes;
      stats.selection_record_cm = round_record.mean_distance_cm;
    }
    if (!round_record.float_targets.distance_cm.empty()) {
      stats.selection_targets_placed = round_record.float_targets.successes;
      stats.selection_targets_cm = mean_of(round_record.float_targets.distance_cm);
    }
    if (!round_record.int8_targets.distance_cm.empty()) {
      stats.selection_targets_int8_placed = round_record.int8_targets.successes;
      stats.selection_targets_int8_cm = mean_of(round_record.int8_targets.distance_cm);
    }
    stats.trajectories_before = trajectories;
    for (int inner = 0; inner < config.badmm.inner_iterations && error.empty(); ++inner) {
      // ---- (a) trajectory step.
      parallel([&](int m) { trajectory_step_of_condition(base, trust_region, m, learners[m], outcomes[m]); });
      error = first_error();
      if (!error.empty()) break;

      // ---- (b) policy step on every condition's samples.
      const auto tp = Clock::now();
      PolicyStepSet step;
      error = build_policy_step_set(config, learners, plants, arch, info.max_increment, itr, &step);
      if (!error.empty()) break;
      cnn::PolicyTrainingSet& set = step.set;
      PolicyStepRecord& record = step.record;
      if (itr == 0 && inner == 0) {
        cnn::ObservationNormalisation fitted = cnn::fit_observation_normalisation(
            arch, set.images.data(), set.joint_info.data(), set.count, config.cnn.image_normalisation);
        fitted.phase_input = config.cnn.phase_input;
        net.set_normalisation(fitted);
      } else if (config.cnn.refit_joint_normalisation) {
        const cnn::ObservationNormalisation refit = cnn::fit_observation_normalisation(
            arch, set.images.data(), set.joint_info.data(), set.count, config.cnn.image_normalisation);
        if (!net.rescale_joint_normalisation(refit.joint_mean, refit.joint_std)) {
          error = "internal: the refitted joint normalisation does not fit the network";
          break;
        }
      }
      if (inner == 0) stats.policy_fresh_rms = cnn::action_rms(net, set, step.fresh_count).error;
      if (callbacks.on_policy_step) {
        record.set = &set;
        callbacks.on_policy_step(record);
        record.set = nullptr;
      }
      const cnn::PolicyTrainReport report = trainer.train(set, pose_on ? &pose_pool : nullptr);
      if (report.status != cnn::PolicyTrainStatus::kOk) {
        error = std::string("CNN training (eq. 11) stopped: ") + cnn::policy_train_status_name(report.status) +
                (report.status == cnn::PolicyTrainStatus::kNonFiniteLoss
                     ? " (non-finite loss or weights; the weights before this step were restored)"
                     : "");
        break;
      }
      if (inner == 0) stats.policy_loss_first = report.first_loss;
      stats.policy_loss_last = report.last_loss;
      stats.policy_action_rms = report.action_rms_error;
      stats.policy_target_rms = report.target_rms;
      stats.policy_set_size = static_cast<int>(set.count);
      if (pose_on) {
        stats.pose_pool_size = static_cast<int>(pose_pool.count);
        stats.pose_pool_cm = pose_cm_per_unit * report.pose_rms_error;
        if (pose_holdout.count > 0) stats.pose_holdout_cm = pose_cm_per_unit * trainer.pose_rms(pose_holdout);
      }
      Eigen::MatrixXd covariance;
      if (cnn::policy_covariance_from_precisions(step.controller_precisions.data(), set.count, dU, &covariance)) {
        policy_covariance = covariance;
      }
      // ---- (c) dual step: the CNN's means on the samples, its linearisation, multipliers, weights.
      // With trust_region: policy only π̂'s KL to the new controller is recorded: the
      // multipliers and weights are BADMM's, and the next round refits π̂ on its own samples.
      // They are updated while the next round's trajectory step is still BADMM's
      // (policy_centre_from_iteration).
      const bool badmm_dual = trust_region_of_round(config.badmm, itr + 1) == TrustRegion::kController;
      for (int m = 0; m < M; ++m) {
        ConditionLearner& L = learners[m];
        const ConditionObservations observed = condition_observations(L.samples, T, image_bytes, static_cast<size_t>(J));
        const std::vector<Eigen::MatrixXd>& X = observed.X;
        const std::vector<Eigen::MatrixXd> policy_mean = network_means(net, observed, dU);
        gps::LinearGaussianPolicy lin;
        const gps::Status st = linearise_policy(observed, &policy_mean, &lin);
        if (st != gps::Status::kOk) {
          error = "condition " + std::to_string(m) + ": policy linearisation: " + gps::status_name(st);
          break;
        }
        if (badmm_dual) {
          L.terms.policy_linearisation = lin;
          update_badmm_multipliers(L.policy, L.precision, X, policy_mean, T, config.badmm.dual, &L.terms);
        }
        gps::TrajectoryDistribution traj;
        Eigen::VectorXd kl;
        if (gps::lqg_forward(L.dynamics, L.policy, &traj) == gps::Status::kOk &&
            gps::trajectory_kl(traj, L.policy, lin, &kl) == gps::Status::kOk) {
          outcomes[m].stats.policy_kl = kl.head(T).sum();
          if (badmm_dual && inner + 1 == config.badmm.inner_iterations) {
            update_policy_weights(kl, itr, T, config.badmm.dual, &L.terms);
          }
        }
        outcomes[m].stats.mean_policy_weight = L.terms.policy_weight.head(T).mean();
      }
      stats.seconds_policy += seconds_since(tp);
      last_set = std::move(set);
    }
    for (int m = 0; m < M; ++m) {
      stats.conditions.push_back(outcomes[m].stats);
      stats.counts.controller += outcomes[m].stats.counts.controller;
      stats.counts.cnn += outcomes[m].stats.counts.cnn;
      stats.label_only += outcomes[m].stats.label_only;
      stats.seconds_sampling += outcomes[m].seconds_sampling;
      stats.seconds_dynamics += outcomes[m].seconds_dynamics;
      stats.seconds_traj_opt += outcomes[m].seconds_traj_opt;
    }
    stats.seconds_sampling += seconds_pose_images;
    stats.seconds_dynamics += seconds_centres;
    if (!error.empty()) {
      result.error = "iteration " + std::to_string(itr) + ": " + error + "; kept the blob of the last good iteration";
      break;
    }
    for (int m = 0; m < M; ++m) {
      ConditionLearner& L = learners[m];
      L.previous_dynamics = L.dynamics;
      L.previous_cost = L.cost_now;
      L.previous_policy = L.sampled_policy;
      L.has_previous = true;
    }
    trajectories += stats.counts.total() + stats.label_only;
    stats.trajectories_after = trajectories;
    result.counts.controller += stats.counts.controller;
    result.counts.cnn += stats.counts.cnn;
    result.label_only += stats.label_only;
    result.blob = cnn_blob_of(controllers(), T, info, net);
    if (config.cnn.network_selection == NetworkSelection::kWeightAverage) {
      recent_networks.push_back(net.weights());
      if (static_cast<int>(recent_networks.size()) > config.cnn.weight_average_networks) {
        recent_networks.erase(recent_networks.begin());
      }
    }
    stats.wall_seconds = seconds_since(wall_start);
    result.history.push_back(stats);
    if (callbacks.on_iteration) callbacks.on_iteration(stats, result.blob);
    if (callbacks.on_network) {
      const Int8Quantisation q =
          quantise_network(config, net.weights(), net.normalisation(), last_set, controllers(), arch, T, info,
                           int8_runs_of);
      callbacks.on_network(itr, result.blob, q.blob);
    }
  }

  // The final CNN (the learning curve's last point).
  NoiselessRuns final_vertices = noiseless_runs(result.blob, base.iterations, nullptr);
  const TrainingRunsRecord final_runs =
      select_best && result.error.empty()
          ? candidate_record(result.blob, std::move(final_vertices), last_set, controllers(), base.iterations)
          : training_runs_record(std::move(final_vertices), {}, {}, {});
  result.final_cnn_distance_cm = final_runs.float_vertices.distance_cm;
  result.final_cnn_successes = final_runs.float_vertices.successes;
  result.final_cnn_int8_distance_cm = final_runs.int8_vertices.distance_cm;
  result.final_cnn_int8_successes = final_runs.int8_vertices.successes;
  for (const Eigen::Vector3d& t : selection_targets) result.selection_targets.push_back({t.x(), t.y(), t.z()});
  if (select_best && result.error.empty()) {
    result.final_selection_record_placed = final_runs.successes;
    result.final_selection_record_cm = final_runs.mean_distance_cm;
  }

  // The network to deploy: the last, unless an earlier one did better at the training
  // conditions (and selection targets; cnn.network_selection; a tie goes to the last). After an
  // error the last good blob stands.
  result.selected_iteration = static_cast<int>(result.history.size()) - 1;
  const bool deploy_earlier = select_best && result.error.empty() && best.iteration >= 0 &&
                              better_training_runs(best.record, final_runs, config.cnn.selection_vertices_first);
  const TrainingRunsRecord& deployed_record = deploy_earlier ? best.record : final_runs;
  if (deploy_earlier) {
    result.blob = best.blob;
    result.selected_iteration = best.iteration;
  }
  result.selected_cnn_distance_cm = deployed_record.float_vertices.distance_cm;
  result.selected_cnn_successes = deployed_record.float_vertices.successes;
  result.selected_cnn_int8_distance_cm = deployed_record.int8_vertices.distance_cm;
  result.selected_cnn_int8_successes = deployed_record.int8_vertices.successes;
  result.selected_target_distance_cm = deployed_record.float_targets.distance_cm;
  result.selected_target_successes = deployed_record.float_targets.successes;
  result.selected_target_int8_distance_cm = deployed_record.int8_targets.distance_cm;
  result.selected_target_int8_successes = deployed_record.int8_targets.successes;
  if (config.cnn.network_selection == NetworkSelection::kWeightAverage && result.error.empty() &&
      !recent_networks.empty()) {
    // The mean network replaces the last in `net` (training is over) and in the blobs.
    cnn::CnnFloatWeights mean;
    std::string why;
    if (!cnn::average_cnn_weights(recent_networks, &mean, &why)) {
      result.error = "weight average: " + why + "; kept the last network";
    } else if (!net.set_weights(mean)) {
      result.error = "weight average: the mean network does not fit the architecture; kept the last network";
    } else {
      result.blob = cnn_blob_of(controllers(), T, info, net);
      result.averaged_networks = static_cast<int>(recent_networks.size());
      const NoiselessRuns mean_runs = noiseless_runs(result.blob, base.iterations, nullptr);
      result.selected_cnn_distance_cm = mean_runs.distance_cm;
      result.selected_cnn_successes = mean_runs.successes;
    }
  }
  const cnn::CnnFloatWeights deployed_weights = deploy_earlier ? best.weights : net.weights();
  const cnn::ObservationNormalisation deployed_normalisation = deploy_earlier ? best.normalisation : net.normalisation();
  const cnn::PolicyTrainingSet& deployed_set = deploy_earlier ? best.training_set : last_set;
  const std::vector<gps::LinearGaussianPolicy> deployed_controllers = deploy_earlier ? best.controllers : controllers();

  export_int8_blob(config, deployed_weights, deployed_normalisation, deployed_set, deployed_controllers, arch, T, info,
                   int8_runs_of, &result);
  return result;
}

}  // namespace gpsplace::host
