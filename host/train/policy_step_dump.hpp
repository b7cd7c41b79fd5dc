#pragma once
// `gpsplace train --dump DIR` with a CNN config: per iteration i, DIR/itr_<iii>/policy_step/
// holds what the BADMM policy step trained on (badmm_trainer.hpp PolicyStepRecord), as .npy
// (C order; images uint8, everything else float64):
//   images.npy        count × H × W × C   camera bytes (HWC)
//   joint_info.npy    count × J           joint angles (rad) and velocities (rad/s)
//   target_action.npy count × dU          the controllers' (shifted, clamped) mean action (rad)
//   precision.npy     count × dU × dU     the weight of eq. 11 (after cnn.precision_weighting)
//   condition.npy, sample.npy, time_step.npy, round.npy, perturbed.npy
//                     count each (integers as float64; perturbed: 1 = a state the simulator
//                     placed near sample `sample`'s visited state, cnn.perturbed_states, or
//                     carried to another target, cnn.shifted_states, or rendered in another
//                     condition's scene, cnn.cross_condition_states; a
//                     round's label-only CNN episodes, sampling.label_runs, are numbered after
//                     its kept samples)
// The reader loads such a directory back for offline studies (tests/badmm/experiments).
#include <string>
#include <vector>

#include "cnn/policy_trainer.hpp"
#include "train/badmm_trainer.hpp"

namespace gpsplace::host {

// Throws std::runtime_error naming the file on a write error.
void write_policy_step_dump(const std::string& dir, const PolicyStepRecord& record);

struct PolicyStepDump {
  cnn::PolicyTrainingSet set;
  std::vector<int> condition, sample, time_step, round, perturbed;
  int image_height = 0, image_width = 0, image_channels = 0;
};

// Loads DIR/itr_<iii>/policy_step (`step_dir` is that directory). Returns false with *error
// naming the file and the disagreement (a missing file, a shape that does not match the
// others) and leaves *out empty.
bool read_policy_step_dump(const std::string& step_dir, PolicyStepDump* out, std::string* error);

}  // namespace gpsplace::host
