#pragma once
// The paper's improved ε-greedy sampling (section II.C). Per condition per iteration:
//   1. run the controller p(u|x) once without noise;  2. run the CNN π(u|o) once without noise;
//   3. the method whose trajectory has the lower cost (Σ_t l_t, eqs. 7–9) is the "main" method;
//   4. the dearer trajectory is dropped;
//   5. N − 2 noisy samples, each from the main method with probability ε, else from the other.
// So N − 1 trajectories per condition per iteration are kept (Table IV counts them). The
// original scheme (`controller`) runs the controller N times with noise.
#include <cstdint>
#include <string>
#include <vector>

namespace gpsplace::host {

enum class SamplingScheme { kEpsilonGreedy, kController };
enum class SampleMethod { kController, kCnn };

const char* sample_method_name(SampleMethod method);  // "controller" / "cnn"
// "epsilon_greedy" / "controller"; parse returns false for anything else.
const char* sampling_scheme_name(SamplingScheme scheme);
bool parse_sampling_scheme(const std::string& text, SamplingScheme* out);

struct EpsilonGreedyPlan {
  SampleMethod main = SampleMethod::kController;  // the cheaper noiseless method (ties: controller)
  std::vector<SampleMethod> noisy;                // N − 2 methods of the noisy samples, in order
};

// Steps 3 and 5 for the two noiseless costs. The draws use the runtime's integer RNG
// (rng.hpp) seeded with `seed`: one rng_uniform per noisy sample, main if u < ε.
// N ≥ 2, ε in [0, 1].
EpsilonGreedyPlan plan_epsilon_greedy(double controller_cost, double cnn_cost, int samples, double epsilon,
                                      uint64_t seed);

// Trajectories kept per method (Table IV).
struct MethodCounts {
  int controller = 0;
  int cnn = 0;
  void add(SampleMethod m) { (m == SampleMethod::kController ? controller : cnn) += 1; }
  int total() const { return controller + cnn; }
};

}  // namespace gpsplace::host
