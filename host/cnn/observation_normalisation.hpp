#pragma once
// Observation normalisation of the CNN policy, fitted on training data: the network sees
// (u8 / 255 - image_mean[c]) / image_std[c] per pixel and (j - joint_mean[k]) / joint_std[k]
// per joint value. Exported as the kSectionObservationNormalisation section (cnn_export.hpp).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cnn/cnn_architecture.hpp"

namespace gpsplace::cnn {

struct ObservationNormalisation {
  std::vector<float> joint_mean;  // [J], rad and rad/s
  std::vector<float> joint_std;   // [J], > 0
  std::vector<float> image_mean;  // [C], pixel scaled to [0, 1]
  std::vector<float> image_std;   // [C], > 0
  // The last of the J joint inputs is the control step's phase t / (T - 1), not an entry of the
  // state (cnn_section.hpp); set by the trainer with cnn.phase_input, exported with the section.
  bool phase_input = false;
};

enum class ImageNormalisation { kGlobal, kPerChannel };

// Identity normalisation (mean 0, std 1) for an architecture.
ObservationNormalisation identity_normalisation(const CnnArchitecture& arch);

// Mean and standard deviation (population, accumulated in double) of `count` samples:
// images count x H x W x C (HWC bytes), joint_info count x J. Stds below `min_std` are raised
// to it (a joint that never moves in the data would otherwise divide by zero).
ObservationNormalisation fit_observation_normalisation(const CnnArchitecture& arch,
                                                       const uint8_t* images,
                                                       const float* joint_info, size_t count,
                                                       ImageNormalisation image_mode,
                                                       float min_std = 1e-3f);

}  // namespace gpsplace::cnn
