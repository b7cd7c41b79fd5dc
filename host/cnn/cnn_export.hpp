#pragma once
// Packing the CNN policy into the blob's CNN sections (layout: gpsplace/cnn_section.hpp):
// permutes PyTorch's layouts into the runtime's (HWC flatten order, HWIO / input-major float
// weights, OHWI / output-major int8 weights) and folds the input zero point into int8 FC biases.
// Each function returns the payload bytes; the caller adds them to a blob (blob_encoder.hpp)
// under kSectionCnnPolicy / kSectionObservationNormalisation.
#include <cstdint>
#include <string>
#include <vector>

#include "cnn/cnn_float_weights.hpp"
#include "cnn/cnn_int8_model.hpp"
#include "cnn/observation_normalisation.hpp"

namespace gpsplace::cnn {

// Float32 section. Sizes must match the architecture (checked: empty result otherwise); a network
// with a linear skip is exported as its deployable_weights (linear_skip_fold.hpp).
std::vector<uint8_t> export_cnn_section_float32(const CnnFloatWeights& weights);

// Int8 section of a quantised model (cnn_quantise.hpp). Empty result with *error set if a
// folded bias leaves int32.
std::vector<uint8_t> export_cnn_section_int8(const CnnInt8Model& model, std::string* error);

std::vector<uint8_t> export_observation_normalisation_section(const ObservationNormalisation& n);

// Index of flattened feature n_torch = (c*Hf + y)*Wf + x (PyTorch, channel-major) in the
// runtime's HWC order (y*Wf + x)*C2 + c.
uint32_t hwc_feature_index(const CnnArchitecture& arch, uint32_t torch_index);

}  // namespace gpsplace::cnn
