#pragma once
// The paper's reported numbers, for the side-by-side tables of `gpsplace reproduce`
// (Deep Reinforcement Learning Algorithm for Object Placement Tasks with Manipulator).
namespace gpsplace::host::paper {

// Table II: placement error (cm) at positions 1–4 under the three weight forms.
constexpr double kTable2Default[4] = {0.99, 1.55, 1.13, 2.97};
constexpr double kTable2Linear[4] = {0.62, 0.48, 0.35, 0.29};
constexpr double kTable2Paper[4] = {0.20, 0.25, 0.33, 0.25};

// Table III: placement error (cm) under the original and the ε-greedy sampling.
constexpr double kTable3Default[4] = {0.69, 0.53, 1.57, 0.47};
constexpr double kTable3EpsilonGreedy[4] = {0.49, 0.56, 0.78, 0.37};

// Table IV: trajectories sampled by the controller and by the CNN policy, 5 simulations.
constexpr int kTable4Controller[5] = {100, 112, 108, 116, 100};
constexpr int kTable4Cnn[5] = {60, 48, 52, 44, 60};

// Table V: placement error (cm) at three positions for peg insertion and book placement.
constexpr double kTable5Peg[3] = {0.50, 0.52, 0.50};
constexpr double kTable5Book[3] = {2.26, 1.81, 1.76};

// Table VI: book attitude error (degrees) at target attitudes 30°, 60°, 90°.
constexpr double kTable6AttitudeDeg[3] = {0.61, 1.08, 0.89};

// Table VII: successes out of 5 at the 4 training vertices and 5 test positions.
constexpr int kTable7Train[4] = {5, 5, 5, 5};
constexpr int kTable7Test[5] = {3, 5, 5, 5, 5};

// Fig. 4: a controller that satisfies the task constraints after this many samples.
constexpr int kFig4SamplesToConstraint = 35;

}  // namespace gpsplace::host::paper
