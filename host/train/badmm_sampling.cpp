#include "train/badmm_sampling.hpp"

#include "gpsplace/rng.hpp"

namespace gpsplace::host {

const char* sample_method_name(SampleMethod method) {
  return method == SampleMethod::kController ? "controller" : "cnn";
}

const char* sampling_scheme_name(SamplingScheme scheme) {
  return scheme == SamplingScheme::kEpsilonGreedy ? "epsilon_greedy" : "controller";
}

bool parse_sampling_scheme(const std::string& text, SamplingScheme* out) {
  if (text == "epsilon_greedy") {
    *out = SamplingScheme::kEpsilonGreedy;
  } else if (text == "controller") {
    *out = SamplingScheme::kController;
  } else {
    return false;
  }
  return true;
}

EpsilonGreedyPlan plan_epsilon_greedy(double controller_cost, double cnn_cost, int samples, double epsilon,
                                      uint64_t seed) {
  EpsilonGreedyPlan plan;
  // A NaN cost never wins: `!(cnn < controller)` keeps the controller.
  plan.main = cnn_cost < controller_cost ? SampleMethod::kCnn : SampleMethod::kController;
  const SampleMethod other = plan.main == SampleMethod::kCnn ? SampleMethod::kController : SampleMethod::kCnn;
  Rng rng;
  rng_seed(&rng, seed);
  for (int i = 0; i + 2 < samples; ++i) {
    plan.noisy.push_back(static_cast<double>(rng_uniform(&rng)) < epsilon ? plan.main : other);
  }
  return plan;
}

}  // namespace gpsplace::host
