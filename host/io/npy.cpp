#include "npy.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>

namespace gpsplace::io {
namespace {

constexpr std::size_t kAlignment = 64;
constexpr std::size_t kPreambleBytes = 10;  // magic (6) + version (2) + header length (2)

bool fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

std::string shape_tuple(const std::vector<std::size_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    s += std::to_string(shape[i]);
    if (i + 1 < shape.size() || shape.size() == 1) s += ",";
    if (i + 1 < shape.size()) s += " ";
  }
  return s + ")";
}

void put_le_double(char* out, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  for (int b = 0; b < 8; ++b) out[b] = static_cast<char>((bits >> (8 * b)) & 0xffu);
}

// Preamble, header and `payload` (already little-endian element bytes) of one array.
bool write_npy_payload(const std::string& path, const char* descr, const std::vector<std::size_t>& shape,
                       const char* payload, std::size_t payload_bytes, std::string* error) {
  std::string header = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': " +
                       shape_tuple(shape) + ", }";
  const std::size_t unpadded = kPreambleBytes + header.size() + 1;  // + '\n'
  const std::size_t padded = (unpadded + kAlignment - 1) / kAlignment * kAlignment;
  header.append(padded - unpadded, ' ');
  header.push_back('\n');
  if (header.size() > 0xffffu) return fail(error, path + ": array shape too long for .npy v1.0");

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return fail(error, path + ": cannot open for writing");
  const char preamble[kPreambleBytes] = {'\x93', 'N', 'U', 'M', 'P', 'Y', '\x01', '\x00',
                                         static_cast<char>(header.size() & 0xffu),
                                         static_cast<char>((header.size() >> 8) & 0xffu)};
  out.write(preamble, sizeof preamble);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(payload, static_cast<std::streamsize>(payload_bytes));
  out.flush();
  if (!out) return fail(error, path + ": write failed");
  return true;
}

std::size_t element_count(const std::vector<std::size_t>& shape) {
  std::size_t count = 1;
  for (std::size_t d : shape) count *= d;
  return count;
}

}  // namespace

bool write_npy(const std::string& path, const double* data, const std::vector<std::size_t>& shape,
               std::string* error) {
  const std::size_t count = element_count(shape);
  if (data == nullptr && count > 0) return fail(error, path + ": no data to write");
  std::vector<char> bytes(8 * count);
  for (std::size_t i = 0; i < count; ++i) put_le_double(bytes.data() + 8 * i, data[i]);
  return write_npy_payload(path, "<f8", shape, bytes.data(), bytes.size(), error);
}

bool write_npy_u8(const std::string& path, const std::uint8_t* data, const std::vector<std::size_t>& shape,
                  std::string* error) {
  const std::size_t count = element_count(shape);
  if (data == nullptr && count > 0) return fail(error, path + ": no data to write");
  return write_npy_payload(path, "|u1", shape, reinterpret_cast<const char*>(data), count, error);
}

bool write_npy_matrix(const std::string& path, const Eigen::MatrixXd& matrix, std::string* error) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c_order = matrix;
  return write_npy(path, c_order.data(),
                   {static_cast<std::size_t>(matrix.rows()), static_cast<std::size_t>(matrix.cols())},
                   error);
}

bool write_npy_vector(const std::string& path, const Eigen::VectorXd& vector, std::string* error) {
  return write_npy(path, vector.data(), {static_cast<std::size_t>(vector.size())}, error);
}

bool write_npy_stack(const std::string& path, const std::vector<Eigen::MatrixXd>& matrices,
               std::string* error) {
  if (matrices.empty()) return fail(error, path + ": empty list of matrices");
  const Eigen::Index rows = matrices[0].rows();
  const Eigen::Index cols = matrices[0].cols();
  std::vector<double> flat;
  flat.reserve(matrices.size() * static_cast<std::size_t>(rows * cols));
  for (std::size_t n = 0; n < matrices.size(); ++n) {
    if (matrices[n].rows() != rows || matrices[n].cols() != cols) {
      return fail(error, path + ": matrix " + std::to_string(n) + " has shape " +
                             std::to_string(matrices[n].rows()) + "x" +
                             std::to_string(matrices[n].cols()) + ", expected " +
                             std::to_string(rows) + "x" + std::to_string(cols));
    }
    for (Eigen::Index r = 0; r < rows; ++r) {
      for (Eigen::Index c = 0; c < cols; ++c) flat.push_back(matrices[n](r, c));
    }
  }
  return write_npy(path, flat.data(),
                   {matrices.size(), static_cast<std::size_t>(rows), static_cast<std::size_t>(cols)},
                   error);
}

bool write_npy_scalar(const std::string& path, double value, std::string* error) {
  return write_npy(path, &value, {}, error);
}

}  // namespace gpsplace::io
