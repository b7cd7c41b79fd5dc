// Blob loader (blob_view.hpp): validates the container, then each section with the validator
// registered for its type, then the consistency between sections. Adding a section type means
// adding one validator and one row to kSectionRules.
#include <string.h>

#include "gpsplace/blob.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/cnn.hpp"
#include "gpsplace/crc32.hpp"
#include "gpsplace/finite.hpp"

namespace gpsplace {
namespace {

Status fail(BlobError* error, Status status, uint32_t offset, const char* field) {
  if (error != nullptr) {
    error->status = status;
    error->offset = offset;
    error->field = field;
  }
  return status;
}


const float* floats_at(const uint8_t* blob, uint32_t offset) {
  return reinterpret_cast<const float*>(blob + offset);
}

Status check_dim(BlobError* error, uint32_t value, uint32_t max, uint32_t offset,
                 const char* field) {
  if (value == 0) return fail(error, Status::kDimensionZero, offset, field);
  if (value > max) return fail(error, Status::kDimensionTooLarge, offset, field);
  return Status::kOk;
}

Status check_finite(BlobError* error, const uint8_t* blob, uint32_t offset, uint32_t count,
                    const char* field) {
  const uint32_t bad = first_non_finite(floats_at(blob, offset), count);
  if (bad != count) return fail(error, Status::kNonFiniteValue, offset + 4 * bad, field);
  return Status::kOk;
}

using SectionValidator = Status (*)(const uint8_t* blob, const SectionInfo& section,
                                    BlobView* view, BlobError* error);

Status validate_tvlg(const uint8_t* blob, const SectionInfo& s, BlobView* view, BlobError* error) {
  if (s.length < kSectionHeaderSize) {
    return fail(error, Status::kSectionLengthMismatch, s.offset, "tvlg.length");
  }
  const uint8_t* p = blob + s.offset;
  const uint32_t m = read_u32_le(p), horizon = read_u32_le(p + 4);
  const uint32_t dx = read_u32_le(p + 8), du = read_u32_le(p + 12);
  Status st;
  if ((st = check_dim(error, m, kMaxConditions, s.offset, "tvlg.M")) != Status::kOk) return st;
  if ((st = check_dim(error, horizon, kMaxHorizon, s.offset + 4, "tvlg.T")) != Status::kOk) return st;
  if ((st = check_dim(error, dx, kMaxStateDim, s.offset + 8, "tvlg.dX")) != Status::kOk) return st;
  if ((st = check_dim(error, du, kMaxActionDim, s.offset + 12, "tvlg.dU")) != Status::kOk) return st;
  // Bounded by the maxima above: fits in 64 bits with room to spare.
  const uint32_t step_floats = tvlg_step_floats(dx, du);
  const uint64_t expected = kSectionHeaderSize + 4ull * m * horizon * step_floats;
  if (expected != s.length) {
    return fail(error, Status::kSectionLengthMismatch, s.offset, "tvlg.length");
  }
  const uint32_t blocks = m * horizon;
  for (uint32_t b = 0; b < blocks; ++b) {
    const uint32_t block_offset = s.offset + kSectionHeaderSize + 4 * b * step_floats;
    if ((st = check_finite(error, blob, block_offset, du * dx, "tvlg.K_t")) != Status::kOk) return st;
    if ((st = check_finite(error, blob, block_offset + 4 * du * dx, du, "tvlg.k_t")) != Status::kOk) return st;
    const uint32_t l_offset = block_offset + 4 * (du * dx + du);
    if ((st = check_finite(error, blob, l_offset, du * du, "tvlg.L_t")) != Status::kOk) return st;
    const float* l = floats_at(blob, l_offset);
    for (uint32_t i = 0; i < du; ++i) {
      if (!(l[i * du + i] > 0.0f)) {
        return fail(error, Status::kNonPositiveCholesky, l_offset + 4 * (i * du + i),
                    "tvlg.L_t diagonal");
      }
      for (uint32_t c = i + 1; c < du; ++c) {
        if (l[i * du + c] != 0.0f) {
          return fail(error, Status::kNonZeroUpperTriangle, l_offset + 4 * (i * du + c),
                      "tvlg.L_t upper triangle");
        }
      }
    }
  }
  view->tvlg.conditions = m;
  view->tvlg.horizon = horizon;
  view->tvlg.state_dim = dx;
  view->tvlg.action_dim = du;
  view->tvlg.steps = floats_at(blob, s.offset + kSectionHeaderSize);
  return Status::kOk;
}

Status validate_safety(const uint8_t* blob, const SectionInfo& s, BlobView* view,
                       BlobError* error) {
  if (s.length < kSectionHeaderSize) {
    return fail(error, Status::kSectionLengthMismatch, s.offset, "safety.length");
  }
  const uint8_t* p = blob + s.offset;
  const uint32_t n = read_u32_le(p);
  for (uint32_t w = 1; w < 4; ++w) {
    if (read_u32_le(p + 4 * w) != 0) {
      return fail(error, Status::kReservedNotZero, s.offset + 4 * w, "safety.reserved");
    }
  }
  Status st;
  if ((st = check_dim(error, n, kMaxJoints, s.offset, "safety.n")) != Status::kOk) return st;
  if (s.length != kSectionHeaderSize + 12 * n) {
    return fail(error, Status::kSectionLengthMismatch, s.offset, "safety.length");
  }
  const uint32_t lower_off = s.offset + kSectionHeaderSize;
  const uint32_t upper_off = lower_off + 4 * n, inc_off = upper_off + 4 * n;
  if ((st = check_finite(error, blob, lower_off, n, "safety.lower")) != Status::kOk) return st;
  if ((st = check_finite(error, blob, upper_off, n, "safety.upper")) != Status::kOk) return st;
  if ((st = check_finite(error, blob, inc_off, n, "safety.max_increment")) != Status::kOk) return st;
  const float* lower = floats_at(blob, lower_off);
  const float* upper = floats_at(blob, upper_off);
  const float* inc = floats_at(blob, inc_off);
  for (uint32_t i = 0; i < n; ++i) {
    if (lower[i] > upper[i]) {
      return fail(error, Status::kBadJointLimits, lower_off + 4 * i, "safety.lower");
    }
    if (!(inc[i] > 0.0f)) {
      return fail(error, Status::kNonPositiveIncrement, inc_off + 4 * i, "safety.max_increment");
    }
  }
  view->safety.joints = n;
  view->safety.lower = lower;
  view->safety.upper = upper;
  view->safety.max_increment = inc;
  return Status::kOk;
}

Status validate_layout(const uint8_t* blob, const SectionInfo& s, BlobView* view,
                       BlobError* error) {
  if (s.length < kSectionHeaderSize) {
    return fail(error, Status::kSectionLengthMismatch, s.offset, "layout.length");
  }
  const uint8_t* p = blob + s.offset;
  const uint32_t n = read_u32_le(p), points = read_u32_le(p + 4), dx = read_u32_le(p + 8);
  if (read_u32_le(p + 12) != 0) {
    return fail(error, Status::kReservedNotZero, s.offset + 12, "layout.reserved");
  }
  Status st;
  if ((st = check_dim(error, n, kMaxJoints, s.offset, "layout.n")) != Status::kOk) return st;
  if (points > kMaxPoints) {
    return fail(error, Status::kDimensionTooLarge, s.offset + 4, "layout.P");
  }
  if (dx != 2 * n + 6 * points) {
    return fail(error, Status::kStateDimMismatch, s.offset + 8, "layout.dX");
  }
  if (s.length != kSectionHeaderSize + 12 * points) {
    return fail(error, Status::kSectionLengthMismatch, s.offset, "layout.length");
  }
  const uint32_t offsets_off = s.offset + kSectionHeaderSize;
  if ((st = check_finite(error, blob, offsets_off, 3 * points, "layout.offsets")) != Status::kOk) {
    return st;
  }
  view->layout.joints = n;
  view->layout.points = points;
  view->layout.state_dim = dx;
  view->layout.point_offsets = floats_at(blob, offsets_off);
  return Status::kOk;
}

Status validate_metadata(const uint8_t* blob, const SectionInfo& s, BlobView* view,
                         BlobError* error) {
  if (s.length < kSectionHeaderSize) {
    return fail(error, Status::kSectionLengthMismatch, s.offset, "metadata.length");
  }
  const uint8_t* p = blob + s.offset;
  const uint32_t m = read_u32_le(p), points = read_u32_le(p + 4), horizon = read_u32_le(p + 8);
  if (read_u32_le(p + 12) != 0) {
    return fail(error, Status::kReservedNotZero, s.offset + 12, "metadata.reserved");
  }
  Status st;
  if ((st = check_dim(error, m, kMaxConditions, s.offset, "metadata.M")) != Status::kOk) return st;
  if (points > kMaxPoints) {
    return fail(error, Status::kDimensionTooLarge, s.offset + 4, "metadata.P");
  }
  if ((st = check_dim(error, horizon, kMaxHorizon, s.offset + 8, "metadata.T")) != Status::kOk) {
    return st;
  }
  const uint32_t floats = m * (3 * points + 1);
  if (s.length != kSectionHeaderSize + 4 * floats) {
    return fail(error, Status::kSectionLengthMismatch, s.offset, "metadata.length");
  }
  const uint32_t records_off = s.offset + kSectionHeaderSize;
  if ((st = check_finite(error, blob, records_off, floats, "metadata.records")) != Status::kOk) {
    return st;
  }
  view->metadata.conditions = m;
  view->metadata.points = points;
  view->metadata.horizon = horizon;
  view->metadata.records = floats_at(blob, records_off);
  return Status::kOk;
}

// A CNN section the CNN runtime rejected: the CnnStatus name is the field of the error.
Status fail_cnn(BlobError* error, CnnStatus status, uint32_t offset) {
  return fail(error, Status::kCnnSectionInvalid, offset, cnn_status_name(status));
}

// kSectionCnnPolicy: validated by the CNN runtime (cnn.hpp). The normalisation, which may come
// before or after it in the table, is kept in view->cnn.normalisation until it is attached in
// validate_consistency.
Status validate_cnn(const uint8_t* blob, const SectionInfo& s, BlobView* view, BlobError* error) {
  CnnModelView model;
  memset(&model, 0, sizeof model);
  const CnnStatus cs = validate_cnn_section(blob + s.offset, s.length, &model);
  if (cs != CnnStatus::kOk) return fail_cnn(error, cs, s.offset);
  model.normalisation = view->cnn.normalisation;
  model.has_normalisation = false;
  view->cnn = model;
  view->has_cnn = true;
  return Status::kOk;
}

Status validate_normalisation(const uint8_t* blob, const SectionInfo& s, BlobView* view,
                              BlobError* error) {
  ObservationNormalisationView norm;
  const CnnStatus cs = validate_observation_normalisation_section(blob + s.offset, s.length, &norm);
  if (cs != CnnStatus::kOk) return fail_cnn(error, cs, s.offset);
  view->cnn.normalisation = norm;
  return Status::kOk;
}

struct SectionRule {
  uint32_t type;
  bool required;
  SectionValidator validate;
};

constexpr SectionRule kSectionRules[] = {
    {kSectionTvlgController, true, validate_tvlg},
    {kSectionSafetyLimits, true, validate_safety},
    {kSectionStateLayout, true, validate_layout},
    {kSectionConditionMetadata, false, validate_metadata},
    {kSectionCnnPolicy, false, validate_cnn},
    {kSectionObservationNormalisation, false, validate_normalisation},
};
constexpr uint32_t kRuleCount = sizeof kSectionRules / sizeof kSectionRules[0];

int rule_index(uint32_t type) {
  for (uint32_t r = 0; r < kRuleCount; ++r) {
    if (kSectionRules[r].type == type) return static_cast<int>(r);
  }
  return -1;
}

// Offset of the first byte of entry i's field, for error reports.
uint32_t entry_field(uint32_t index, uint32_t field) { return section_entry_offset(index) + field; }

Status validate_container(const uint8_t* bytes, size_t capacity, BlobView* v, BlobError* error) {
  if (capacity < kBlobHeaderSize) return fail(error, Status::kTruncated, 0, "header");
  if (read_u32_le(bytes + header_offset::kMagic) != kBlobMagic) {
    return fail(error, Status::kBadMagic, header_offset::kMagic, "header.magic");
  }
  const uint16_t version = read_u16_le(bytes + header_offset::kVersion);
  if (version != kBlobFormatVersion) {
    return fail(error, Status::kUnsupportedVersion, header_offset::kVersion, "header.format_version");
  }
  if (read_u16_le(bytes + header_offset::kHeaderSize) != kBlobHeaderSize) {
    return fail(error, Status::kBadHeaderSize, header_offset::kHeaderSize, "header.header_size");
  }
  const uint32_t total = read_u32_le(bytes + header_offset::kTotalSize);
  if (total < kBlobHeaderSize) {
    return fail(error, Status::kBadHeaderSize, header_offset::kTotalSize, "header.total_size");
  }
  if (total > kMaxBlobBytes) {
    return fail(error, Status::kDimensionTooLarge, header_offset::kTotalSize, "header.total_size");
  }
  if (total > capacity) return fail(error, Status::kTruncated, header_offset::kTotalSize, "header.total_size");
  const uint32_t crc = crc32_update(0, bytes + kBlobCrcStart, total - kBlobCrcStart);
  if (crc != read_u32_le(bytes + header_offset::kCrc)) {
    return fail(error, Status::kBadCrc, header_offset::kCrc, "header.crc32");
  }
  const uint32_t flags = read_u32_le(bytes + header_offset::kFlags);
  if (flags != 0) return fail(error, Status::kUnknownFlags, header_offset::kFlags, "header.flags");
  for (uint32_t w = 0; w < 2; ++w) {
    if (read_u32_le(bytes + header_offset::kReserved + 4 * w) != 0) {
      return fail(error, Status::kReservedNotZero, header_offset::kReserved + 4 * w, "header.reserved");
    }
  }
  const uint32_t count = read_u32_le(bytes + header_offset::kSectionCount);
  if (count == 0) return fail(error, Status::kMissingSection, header_offset::kSectionCount, "header.section_count");
  if (count > kMaxSections) {
    return fail(error, Status::kTooManySections, header_offset::kSectionCount, "header.section_count");
  }
  const uint32_t table_end = section_entry_offset(count);
  if (table_end > total) {
    return fail(error, Status::kSectionTableOutOfRange, header_offset::kSectionCount, "section table");
  }
  v->bytes = bytes;
  v->total_size = total;
  v->format_version = version;
  v->flags = flags;
  v->section_count = count;
  for (uint32_t i = 0; i < count; ++i) {
    const uint8_t* e = bytes + section_entry_offset(i);
    SectionInfo& s = v->sections[i];
    s.type = read_u32_le(e + entry_offset::kType);
    s.offset = read_u32_le(e + entry_offset::kOffset);
    s.length = read_u32_le(e + entry_offset::kLength);
    if (read_u32_le(e + entry_offset::kReserved) != 0) {
      return fail(error, Status::kReservedNotZero, entry_field(i, entry_offset::kReserved), "section.reserved");
    }
    if (s.offset % kSectionAlignment != 0) {
      return fail(error, Status::kSectionMisaligned, entry_field(i, entry_offset::kOffset), "section.offset");
    }
    // offset < total and offset + length <= total, written so that it cannot wrap around. A
    // section must start inside the blob: an empty one at the very end would otherwise reach
    // its validator and be reported at a byte past the blob.
    if (s.offset >= total || s.length > total - s.offset) {
      return fail(error, Status::kSectionOutOfRange, entry_field(i, entry_offset::kLength), "section.length");
    }
    if (s.offset < table_end) {
      return fail(error, Status::kSectionOverlap, entry_field(i, entry_offset::kOffset), "section.offset");
    }
    if (rule_index(s.type) < 0) {
      return fail(error, Status::kUnknownSectionType, entry_field(i, entry_offset::kType), "section.type");
    }
    for (uint32_t j = 0; j < i; ++j) {
      const SectionInfo& o = v->sections[j];
      if (o.type == s.type) {
        return fail(error, Status::kDuplicateSection, entry_field(i, entry_offset::kType), "section.type");
      }
      const bool disjoint = s.offset + s.length <= o.offset || o.offset + o.length <= s.offset;
      if (!disjoint) {
        return fail(error, Status::kSectionOverlap, entry_field(i, entry_offset::kOffset), "section.offset");
      }
    }
  }
  return Status::kOk;
}

Status validate_consistency(const BlobView& v, BlobError* error, const uint32_t* section_offset) {
  // section_offset[r]: blob offset of the section of rule r (present sections only).
  const uint32_t tvlg_off = section_offset[0], safety_off = section_offset[1];
  const uint32_t layout_off = section_offset[2], meta_off = section_offset[3];
  if (v.layout.joints != v.safety.joints) {
    return fail(error, Status::kJointCountMismatch, layout_off, "layout.n");
  }
  if (v.tvlg.action_dim != v.safety.joints) {
    return fail(error, Status::kActionDimMismatch, tvlg_off + 12, "tvlg.dU");
  }
  if (v.tvlg.state_dim != v.layout.state_dim) {
    return fail(error, Status::kStateDimMismatch, tvlg_off + 8, "tvlg.dX");
  }
  (void)safety_off;
  const uint32_t cnn_off = section_offset[4], norm_off = section_offset[5];
  if (v.has_cnn) {
    if (norm_off == 0) {
      return fail(error, Status::kMissingSection, cnn_off, "observation_normalisation section");
    }
    if (v.cnn.dims.action_dim != v.safety.joints) {
      return fail(error, Status::kActionDimMismatch, cnn_off + cnn_header_offset::kActionDim,
                  "cnn.action_dim");
    }
    // The CNN reads the first joint_dim entries of x: [q, qd] (Table I) or all of x; with the
    // phase input (cnn_section.hpp) one fewer, the last input being the step's phase.
    const uint32_t from_state = cnn_state_input_count(v.cnn);
    if (from_state != 2 * v.layout.joints && from_state != v.layout.state_dim) {
      return fail(error, Status::kJointCountMismatch, cnn_off + cnn_header_offset::kJointDim,
                  "cnn.joint_dim");
    }
  } else if (norm_off != 0) {
    return fail(error, Status::kMissingSection, norm_off, "cnn_policy section");
  }
  if (v.metadata.conditions != 0) {
    if (v.metadata.conditions != v.tvlg.conditions) {
      return fail(error, Status::kConditionCountMismatch, meta_off, "metadata.M");
    }
    if (v.metadata.points != v.layout.points) {
      return fail(error, Status::kPointCountMismatch, meta_off + 4, "metadata.P");
    }
    if (v.metadata.horizon != v.tvlg.horizon) {
      return fail(error, Status::kHorizonMismatch, meta_off + 8, "metadata.T");
    }
  }
  return Status::kOk;
}

}  // namespace

Status blob_load(const uint8_t* bytes, size_t capacity, BlobView* view, BlobError* error) {
  if (error != nullptr) {
    error->status = Status::kOk;
    error->offset = 0;
    error->field = "";
  }
  if (bytes == nullptr || view == nullptr) return fail(error, Status::kNullArgument, 0, "arguments");
  memset(view, 0, sizeof *view);
  if (reinterpret_cast<uintptr_t>(bytes) % 4 != 0) {
    return fail(error, Status::kMisalignedBuffer, 0, "buffer address");
  }
  BlobView v;
  memset(&v, 0, sizeof v);
  Status st = validate_container(bytes, capacity, &v, error);
  if (st != Status::kOk) return st;
  uint32_t section_offset[kRuleCount] = {};
  bool present[kRuleCount] = {};
  for (uint32_t i = 0; i < v.section_count; ++i) {
    const int r = rule_index(v.sections[i].type);
    st = kSectionRules[r].validate(bytes, v.sections[i], &v, error);
    if (st != Status::kOk) return st;
    present[r] = true;
    section_offset[r] = v.sections[i].offset;
  }
  for (uint32_t r = 0; r < kRuleCount; ++r) {
    if (kSectionRules[r].required && !present[r]) {
      return fail(error, Status::kMissingSection, header_offset::kSectionCount, "section table");
    }
  }
  st = validate_consistency(v, error, section_offset);
  if (st != Status::kOk) return st;
  if (v.has_cnn) {
    const CnnStatus cs = cnn_attach_normalisation(&v.cnn, v.cnn.normalisation);
    if (cs != CnnStatus::kOk) return fail_cnn(error, cs, section_offset[5]);
  }
  *view = v;
  return Status::kOk;
}

}  // namespace gpsplace
