#pragma once
// PNG output of an RGB image (libpng, 8 bits per channel, no interlace).
#include <string>

#include "sim/image.hpp"

namespace gpsplace::sim {

// Writes `image` to `path`. Returns false and sets *error (naming the file) on failure.
bool write_png(const Image& image, const std::string& path, std::string* error);

}  // namespace gpsplace::sim
