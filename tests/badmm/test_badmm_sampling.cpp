// The paper's ε-greedy sampling (section II.C): main-method choice, the count of noisy samples,
// their split between the methods, determinism per seed.
#include <gtest/gtest.h>

#include <cmath>

#include "train/badmm_sampling.hpp"

namespace gpsplace::host {
namespace {

int count(const EpsilonGreedyPlan& plan, SampleMethod m) {
  int c = 0;
  for (SampleMethod s : plan.noisy) c += s == m ? 1 : 0;
  return c;
}

TEST(EpsilonGreedy, CheaperNoiselessTrajectoryIsTheMainMethod) {
  EXPECT_EQ(plan_epsilon_greedy(1.0, 2.0, 5, 0.95, 7).main, SampleMethod::kController);
  EXPECT_EQ(plan_epsilon_greedy(2.0, 1.0, 5, 0.95, 7).main, SampleMethod::kCnn);
  EXPECT_EQ(plan_epsilon_greedy(1.0, 1.0, 5, 0.95, 7).main, SampleMethod::kController);  // tie
  EXPECT_EQ(plan_epsilon_greedy(1.0, std::nan(""), 5, 0.95, 7).main, SampleMethod::kController);
}

TEST(EpsilonGreedy, DrawsNMinusTwoNoisySamples) {
  for (int N : {2, 3, 5, 9}) EXPECT_EQ(plan_epsilon_greedy(1.0, 2.0, N, 0.95, 3).noisy.size(), size_t(N - 2));
}

TEST(EpsilonGreedy, EpsilonOneAlwaysMainEpsilonZeroAlwaysOther) {
  const EpsilonGreedyPlan all_main = plan_epsilon_greedy(3.0, 1.0, 50, 1.0, 5);
  EXPECT_EQ(count(all_main, SampleMethod::kCnn), 48);
  const EpsilonGreedyPlan all_other = plan_epsilon_greedy(3.0, 1.0, 50, 0.0, 5);
  EXPECT_EQ(count(all_other, SampleMethod::kController), 48);
}

TEST(EpsilonGreedy, SmallCaseIsDeterministicPerSeed) {
  // N = 5 as in the paper: 3 noisy samples, from the main method with probability 0.95.
  const EpsilonGreedyPlan a = plan_epsilon_greedy(1.0, 2.0, 5, 0.95, 42);
  const EpsilonGreedyPlan b = plan_epsilon_greedy(1.0, 2.0, 5, 0.95, 42);
  ASSERT_EQ(a.noisy.size(), 3u);
  EXPECT_EQ(a.noisy, b.noisy);
  // Over many seeds the kept trajectories per condition (1 noiseless + 3 noisy) split about
  // 1 + 3·0.95 : 3·0.05 between main and other.
  MethodCounts counts;
  const int runs = 4000;
  for (int seed = 0; seed < runs; ++seed) {
    const EpsilonGreedyPlan p = plan_epsilon_greedy(1.0, 2.0, 5, 0.95, static_cast<uint64_t>(seed));
    counts.add(p.main);
    for (SampleMethod m : p.noisy) counts.add(m);
  }
  EXPECT_EQ(counts.total(), 4 * runs);
  const double other_fraction = static_cast<double>(counts.cnn) / (3.0 * runs);
  EXPECT_NEAR(other_fraction, 0.05, 0.01);
}

TEST(EpsilonGreedy, SchemeNames) {
  SamplingScheme s;
  ASSERT_TRUE(parse_sampling_scheme("epsilon_greedy", &s));
  EXPECT_EQ(s, SamplingScheme::kEpsilonGreedy);
  ASSERT_TRUE(parse_sampling_scheme("controller", &s));
  EXPECT_EQ(s, SamplingScheme::kController);
  EXPECT_FALSE(parse_sampling_scheme("greedy", &s));
  EXPECT_STREQ(sample_method_name(SampleMethod::kCnn), "cnn");
}

}  // namespace
}  // namespace gpsplace::host
