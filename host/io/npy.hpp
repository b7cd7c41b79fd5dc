#pragma once
// Writer for NumPy .npy files (format version 1.0): float64 (or uint8 for images), little-endian,
// C order, any shape including 0-d (a scalar). Used to dump training data and diagnostics for
// Python and for the offline tools (npy_read.hpp reads these files back).
//
// Layout: magic "\x93NUMPY", version 1 0, uint16 little-endian header length, then an ASCII
// dict {'descr': '<f8', 'fortran_order': False, 'shape': (...), } padded with spaces and a
// final '\n' so that the data starts at a multiple of 64 bytes, then the values.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace gpsplace::io {

// Writes prod(shape) doubles from `data` (row-major / C order). An empty shape writes a 0-d
// array holding data[0]. Returns false and sets *error (if non-null) naming the path when
// the file cannot be written or the header would not fit a v1.0 file.
bool write_npy(const std::string& path, const double* data, const std::vector<std::size_t>& shape,
               std::string* error);

// The same for bytes ('|u1'), e.g. camera images N×H×W×C.
bool write_npy_u8(const std::string& path, const std::uint8_t* data, const std::vector<std::size_t>& shape,
                  std::string* error);

// A matrix as a 2-D array (rows, cols), converted to C order.
bool write_npy_matrix(const std::string& path, const Eigen::MatrixXd& matrix, std::string* error);

// A vector as a 1-D array (n,).
bool write_npy_vector(const std::string& path, const Eigen::VectorXd& vector, std::string* error);

// Equal-shaped matrices as a 3-D array (count, rows, cols), e.g. N samples of T×dX.
// Fails (with a message) if the shapes differ or the list is empty.
bool write_npy_stack(const std::string& path, const std::vector<Eigen::MatrixXd>& matrices,
               std::string* error);

// A scalar as a 0-d array.
bool write_npy_scalar(const std::string& path, double value, std::string* error);

}  // namespace gpsplace::io
