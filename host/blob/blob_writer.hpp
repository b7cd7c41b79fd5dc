#pragma once
// Host-side parameter blob writer and reader (format in include/gpsplace/blob.hpp).
//
// The trainer fills a BlobSpec in its natural layout (K_t row-major dU x dX, in double or float)
// and write_blob converts it to the stored format (float32, K column-major) through the
// runtime's own encoder, then loads the result with the runtime's loader: a blob that
// write_blob returns is one the target accepts.
#include <cstdint>
#include <string>
#include <vector>

#include "gpsplace/blob_view.hpp"
#include "gpsplace/status.hpp"

namespace gpsplace::host {

// TVLG controllers for M conditions over T steps. Step (c, t) has index c*T + t.
struct TvlgSpec {
  uint32_t conditions = 0;  // M
  uint32_t horizon = 0;     // T
  uint32_t state_dim = 0;   // dX
  uint32_t action_dim = 0;  // dU
  std::vector<double> K;    // M*T blocks of dU x dX, row-major: K[(c*T+t)*dU*dX + i*dX + j]
  std::vector<double> k;    // M*T blocks of dU
  std::vector<double> L;    // M*T blocks of dU x dU lower-triangular Cholesky factors, row-major

  // Sizes K, k and L for the dimensions (zero-filled).
  void resize(uint32_t m, uint32_t t, uint32_t dx, uint32_t du);
  // Copies one step's K (row-major), k and L (row-major) from double or float arrays.
  void set_step(uint32_t c, uint32_t t, const double* gain, const double* offset, const double* chol);
  void set_step(uint32_t c, uint32_t t, const float* gain, const float* offset, const float* chol);
};

struct SafetySpec {
  std::vector<double> lower;          // rad, one per joint
  std::vector<double> upper;          // rad
  std::vector<double> max_increment;  // rad per control step
};

struct StateLayoutSpec {
  uint32_t joints = 0;
  std::vector<double> point_offsets;  // P x 3, m, tool-flange frame
};

struct ConditionSpec {
  std::vector<double> target_points;  // 3P, m, base frame
  double target_attitude_z = 0.0;     // rad
};

struct BlobSpec {
  TvlgSpec tvlg;
  SafetySpec safety;
  StateLayoutSpec layout;
  std::vector<ConditionSpec> conditions;  // empty: no metadata section
};

// Encodes and validates. Throws std::invalid_argument naming the field when the spec's array
// sizes do not match its dimensions or when the loader rejects the result (message includes
// the status name, e.g. "kNonPositiveCholesky at byte 1234 (tvlg.L_t diagonal)").
std::vector<uint8_t> write_blob(const BlobSpec& spec);

// Writes `bytes` to `path` atomically: a temporary file in the same directory, fsync, rename,
// fsync of the directory. Throws std::runtime_error naming the path on failure.
void write_blob_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes);

// A blob file read into memory and validated. The view points into `bytes` (16-byte aligned
// heap memory); the object is movable but not copyable so that the view stays valid.
struct ValidatedBlob {
  std::vector<uint8_t> bytes;
  BlobView view{};
  BlobError error{};
  Status status = Status::kNullArgument;

  ValidatedBlob() = default;
  ValidatedBlob(const ValidatedBlob&) = delete;
  ValidatedBlob& operator=(const ValidatedBlob&) = delete;
  ValidatedBlob(ValidatedBlob&&) = default;
  ValidatedBlob& operator=(ValidatedBlob&&) = default;
};

// Reads and validates `path`. Returns false with `*message` set when the file cannot be read;
// otherwise true, with out->status saying whether the blob is valid.
bool read_blob_file(const std::string& path, ValidatedBlob* out, std::string* message);

// Validates bytes already in memory (copied into out->bytes).
void load_blob_bytes(const std::vector<uint8_t>& bytes, ValidatedBlob* out);

// "kBadCrc at byte 4 (header.crc32)".
std::string describe_blob_error(const BlobError& error);

}  // namespace gpsplace::host
