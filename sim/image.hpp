#pragma once
// An 8-bit RGB image, row-major, top row first: pixel (x, y) is rgb[3 * (y * width + x) + c].
#include <cstdint>
#include <vector>

namespace gpsplace::sim {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // 3 · width · height bytes
};

}  // namespace gpsplace::sim
