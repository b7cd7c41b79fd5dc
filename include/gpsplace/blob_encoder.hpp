#pragma once
// Heap-free encoder of parameter blobs (format in blob.hpp): writes exactly the dimensions and
// values it is given, without judging them, so that tests can build invalid blobs too; the
// loader is the judge. Host tools use it through host/blob/blob_writer.hpp.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/status.hpp"

namespace gpsplace {

struct BlobContents {
  uint32_t flags;
  // TVLG controller; omitted when `tvlg_steps` is null.
  uint32_t conditions;  // M
  uint32_t horizon;     // T
  uint32_t state_dim;   // dX
  uint32_t action_dim;  // dU
  const float* tvlg_steps;  // M*T step blocks in stored order (blob.hpp)
  // Safety limits; omitted when `lower` is null.
  uint32_t safety_joints;
  const float* lower;
  const float* upper;
  const float* max_increment;
  // State layout; omitted when `layout_joints` is 0.
  uint32_t layout_joints;
  uint32_t layout_points;
  const float* point_offsets;  // P x 3
  // Condition metadata; omitted when `condition_records` is null.
  uint32_t metadata_conditions;
  uint32_t metadata_points;
  uint32_t metadata_horizon;
  const float* condition_records;  // metadata_conditions * (3P + 1)
};

// Bytes `blob_encode` writes for these contents (0 when a dimension product overflows 32 bits).
size_t blob_encoded_size(const BlobContents& contents);

// Writes the blob into out[0, capacity); *written receives its size.
Status blob_encode(const BlobContents& contents, uint8_t* out, size_t capacity, size_t* written);

// Recomputes the CRC field of a blob whose bytes were changed (tools and tests). `size` must be
// at least kBlobHeaderSize; the CRC covers [8, min(total_size, size)).
void blob_reseal(uint8_t* bytes, size_t size);

}  // namespace gpsplace
