#pragma once
// Parameter blob, format version 1: the one definition host tools and firmware share.
//
// A blob is a little-endian byte image, flashed to the controller or loaded from a file:
//
//   offset  size  field
//   0       4     magic             kBlobMagic, the bytes "GPSB"
//   4       4     crc32             CRC-32 (crc32.hpp) of bytes [8, total_size)
//   8       2     format_version    kBlobFormatVersion
//   10      2     header_size       kBlobHeaderSize; the section table starts here
//   12      4     total_size        bytes in the blob, header included
//   16      4     flags             none defined in version 1: must be 0
//   20      4     section_count     1..kMaxSections
//   24      8     reserved          must be 0
//   32      16*N  section table     N entries of {type u32, offset u32, length u32, reserved u32=0}
//
// Section payloads start at multiples of kSectionAlignment (16) bytes from the start of the blob,
// do not overlap each other or the header/table, and lie inside total_size. Padding between
// sections is zero when written and covered by the CRC. Every payload starts with a 16-byte
// header of four u32 (dimensions, then zero reserved words) followed by float32 arrays, so all
// floats are 4-byte aligned whenever the blob buffer is (the loader requires a 4-byte aligned
// buffer and then reads the floats in place: the blob bytes are the weights).
//
// Section payloads (u32 fields first, then float32 arrays; all floats must be finite):
//
// kSectionTvlgController: {M conditions, T horizon, dX state dim, dU action dim}, then for
//   c = 0..M-1, t = 0..T-1 one step block of kTvlgStepFloats(dX, dU) floats:
//     K_t  dU x dX gain, stored column-major: element (i, j) at j*dU + i, so that the
//          executor sweeps x_t once (u += K[:, j] x_j);
//     k_t  dU offset;
//     L_t  dU x dU lower Cholesky factor of the action covariance Sigma_t = L_t L_t^T,
//          row-major, element (i, l) at i*dU + l; diagonal > 0, zeros above the diagonal.
//   The controller is u_t = K_t x_t + k_t + L_t eps_t, eps_t ~ N(0, I); the commanded joint
//   position is theta_t + u_t (u_t are joint increments, rad).
// kSectionSafetyLimits: {n joints, 0, 0, 0}, then lower[n], upper[n] joint limits (rad,
//   lower <= upper) and max_increment[n] (rad per control step, > 0).
// kSectionStateLayout: {n joints, P points, dX, 0} with dX == 2n + 6P, then point offsets
//   o_i (P x 3, m) in the tool-flange frame. The state is
//   x = [q (n), qd (n), p_i = R o_i + p (3P), v_i = v + w x (R o_i) (3P)], see state.hpp.
// kSectionConditionMetadata: {M, P, T, 0}, then per condition 3P target point coordinates in
//   the base frame (m) and one target attitude about z (rad). Informational (evaluation
//   reports); optional.
// kSectionCnnPolicy, kSectionObservationNormalisation: the CNN policy and the normalisation of
//   its observations, optional but only together; payload layout in cnn_section.hpp. The loader
//   validates them with the CNN runtime's validators (a rejection is Status::kCnnSectionInvalid
//   with the CnnStatus name as the error field) and checks action_dim == n and joint_dim == 2n
//   (the network reads [q, qd], Table I) or joint_dim == dX (it reads all of x, with the
//   end-effector points and velocities the controllers see); with the normalisation section's
//   phase input, joint_dim - 1 is one of them and the last input is the step's phase.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/limits.hpp"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the blob is read in place: the runtime supports little-endian targets only");

namespace gpsplace {

constexpr uint32_t kBlobMagic = 0x42535047u;  // "GPSB" read as a little-endian u32
constexpr uint16_t kBlobFormatVersion = 1;
constexpr uint16_t kBlobHeaderSize = 32;
constexpr uint32_t kSectionEntrySize = 16;
constexpr uint32_t kSectionAlignment = 16;
constexpr uint32_t kSectionHeaderSize = 16;  // the four u32 at the start of every payload
constexpr uint32_t kBlobCrcStart = 8;        // the CRC covers [kBlobCrcStart, total_size)

// Byte offsets of the header fields.
namespace header_offset {
constexpr uint32_t kMagic = 0;
constexpr uint32_t kCrc = 4;
constexpr uint32_t kVersion = 8;
constexpr uint32_t kHeaderSize = 10;
constexpr uint32_t kTotalSize = 12;
constexpr uint32_t kFlags = 16;
constexpr uint32_t kSectionCount = 20;
constexpr uint32_t kReserved = 24;  // 8 bytes
}  // namespace header_offset

// Byte offsets inside one section-table entry.
namespace entry_offset {
constexpr uint32_t kType = 0;
constexpr uint32_t kOffset = 4;
constexpr uint32_t kLength = 8;
constexpr uint32_t kReserved = 12;
}  // namespace entry_offset

enum SectionType : uint32_t {
  kSectionTvlgController = 1,
  kSectionSafetyLimits = 2,
  kSectionStateLayout = 3,
  kSectionConditionMetadata = 4,
  kSectionCnnPolicy = 5,                 // cnn_section.hpp
  kSectionObservationNormalisation = 6,  // cnn_section.hpp
};

// Floats in one TVLG step block: K (dU*dX), k (dU), L (dU*dU).
constexpr uint32_t tvlg_step_floats(uint32_t state_dim, uint32_t action_dim) {
  return action_dim * state_dim + action_dim + action_dim * action_dim;
}

// Byte offset of entry `index` of the section table.
constexpr uint32_t section_entry_offset(uint32_t index) {
  return kBlobHeaderSize + index * kSectionEntrySize;
}

// Little-endian field access, independent of alignment.
inline uint16_t read_u16_le(const uint8_t* p) {
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
inline uint32_t read_u32_le(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
inline void write_u16_le(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void write_u32_le(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
  p[2] = static_cast<uint8_t>(v >> 16);
  p[3] = static_cast<uint8_t>(v >> 24);
}

}  // namespace gpsplace
