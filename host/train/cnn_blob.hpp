#pragma once
// A deployable CNN-policy blob: the trainer's controller blob (TVLG controllers, safety limits,
// state layout, condition metadata; controller_export.hpp) with the two CNN sections added —
// the network (float32 or int8, cnn_section.hpp) and its observation normalisation. What
// `gpsplace train` writes for a CNN config and what `gpsplace eval --policy cnn` runs.
#include <cstdint>
#include <utility>
#include <vector>

namespace gpsplace::host {

// A copy of the valid blob `base` with `extra` sections ({type, payload}) appended: the section
// table grows, every payload is re-laid out at 16-byte alignment with zero padding, and the
// total size and CRC are recomputed. Throws std::invalid_argument if `base` does not load, if a
// type is already present or if the result does not load (message names the status and field).
std::vector<uint8_t> append_blob_sections(const std::vector<uint8_t>& base,
                                          const std::vector<std::pair<uint32_t, std::vector<uint8_t>>>& extra);

// The controller blob plus kSectionCnnPolicy (`cnn_section`) and kSectionObservationNormalisation.
std::vector<uint8_t> cnn_policy_blob(const std::vector<uint8_t>& controller_blob,
                                     const std::vector<uint8_t>& cnn_section,
                                     const std::vector<uint8_t>& normalisation_section);

}  // namespace gpsplace::host
