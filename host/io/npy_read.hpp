#pragma once
// Reader for the .npy files npy.hpp writes: format version 1.0, C order, little-endian float64
// ('<f8') or bytes ('|u1'). For the offline tools that reload training dumps; anything else
// (another dtype, Fortran order, a truncated file) is refused with a message naming the file
// and what is wrong.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gpsplace::io {

struct NpyArray {
  std::vector<std::size_t> shape;  // empty for a 0-d array
  bool is_bytes = false;           // '|u1': values in `bytes`; '<f8': values in `values`
  std::vector<double> values;
  std::vector<std::uint8_t> bytes;

  std::size_t count() const;       // product of shape (1 for 0-d)
};

// Returns false and sets *error (if non-null) naming `path` on any problem; *out is then
// left empty.
bool read_npy(const std::string& path, NpyArray* out, std::string* error);

}  // namespace gpsplace::io
