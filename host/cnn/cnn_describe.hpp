#pragma once
// Human- and machine-readable description of a CNN section for `gpsplace inspect`.
#include <cstdint>
#include <string>

namespace gpsplace::cnn {

// JSON text: {"valid", "status", "format", "image", "layers": [{name, type, input, output,
// weights, weight_bytes, bias_bytes, ...}], "tensors": [{name, scale, zero_point}] (int8),
// per-layer shift range and weight-scale-free multiplier range (int8), "total_bytes"}.
// The payload is validated with the runtime's validator first; an invalid payload gives
// {"valid": false, "status": "<CnnStatus name>"}.
std::string describe_cnn_section(const uint8_t* payload, uint32_t length);

}  // namespace gpsplace::cnn
