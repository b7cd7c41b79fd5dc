// Crafted bad parameter blobs: every one is rejected by blob_load with its own expected status,
// byte offset and field, and none is read out of bounds (each is loaded from a heap buffer of
// exactly its size, so in the sanitizer build any read past the end is an ASan report).
//
// Base blob and layout: bad_blob_util.hpp. CNN sections: test_bad_cnn_blobs.cpp.
#include <algorithm>
#include <string>
#include <vector>

#include "bad_blob_util.hpp"

namespace gpsplace {
namespace {

using namespace badinput;

TEST(BadBlobs, BaseLayout) {
  const Bytes b = base_blob();
  ASSERT_EQ(b.size(), kTotal);
  BlobError error{};
  ASSERT_EQ(load(b, b.size(), &error), Status::kOk) << error.field;
  const uint32_t offsets[] = {kTvlg, kSafety, kLayout, kMeta};
  const uint32_t types[] = {kSectionTvlgController, kSectionSafetyLimits, kSectionStateLayout,
                            kSectionConditionMetadata};
  for (uint32_t i = 0; i < 4; ++i) {
    EXPECT_EQ(read_u32_le(b.data() + entry(i, entry_offset::kType)), types[i]);
    EXPECT_EQ(read_u32_le(b.data() + entry(i, entry_offset::kOffset)), offsets[i]);
  }
}

// Every prefix of the blob (every byte of the header, every section boundary and everything in
// between) with the header untouched: the buffer is shorter than total_size.
TEST(BadBlobs, TruncatedAtEveryByte) {
  const Bytes b = base_blob();
  for (size_t cut = 0; cut < b.size(); ++cut) {
    const Expect want = cut < kBlobHeaderSize ? Expect{Status::kTruncated, 0, "header"}
                                              : Expect{Status::kTruncated, 12, "header.total_size"};
    expect_rejected("prefix " + std::to_string(cut), b, cut, want);
  }
}

// Cut at each section boundary (and one byte either side) with total_size set to the cut and
// the CRC re-sealed: the cut falls inside the table or a section.
TEST(BadBlobs, TruncatedAndResealedAtSectionBoundaries) {
  const Bytes b = base_blob();
  const uint32_t boundaries[] = {32, 48, 95, 96, 97, 735, 736, 737, 776, 783, 784, 785, 812, 815, 816, 817, 863};
  for (uint32_t cut : boundaries) {
    Bytes t(b.begin(), b.begin() + cut);
    t = with_u32(t, header_offset::kTotalSize, cut);
    Expect want{Status::kSectionOutOfRange, kAny, "section.length"};
    if (cut < 96) want = {Status::kSectionTableOutOfRange, header_offset::kSectionCount, "section table"};
    // The first entry whose section does not fit is the one reported.
    const uint32_t ends[] = {736, 776, 812, 864};
    for (uint32_t i = 0; i < 4 && cut >= 96; ++i) {
      if (ends[i] > cut) {
        want.offset = static_cast<int>(entry(i, entry_offset::kLength));
        break;
      }
    }
    expect_rejected("cut+reseal " + std::to_string(cut), t, want);
  }
}

TEST(BadBlobs, HeaderFieldsOffByOne) {
  const Bytes b = base_blob();
  auto u32 = [&](uint32_t at) { return read_u32_le(b.data() + at); };
  auto u16 = [&](uint32_t at) { return read_u16_le(b.data() + at); };
  using H = std::pair<const char*, std::pair<Bytes, Expect>>;
  const std::vector<H> cases = {
      {"magic+1", {with_u32(b, 0, kBlobMagic + 1), {Status::kBadMagic, 0, "header.magic"}}},
      {"magic-1", {with_u32(b, 0, kBlobMagic - 1), {Status::kBadMagic, 0, "header.magic"}}},
      {"crc+1", {with_u32(b, 4, u32(4) + 1, false), {Status::kBadCrc, 4, "header.crc32"}}},
      {"crc-1", {with_u32(b, 4, u32(4) - 1, false), {Status::kBadCrc, 4, "header.crc32"}}},
      {"version+1", {with_u16(b, 8, u16(8) + 1), {Status::kUnsupportedVersion, 8, "header.format_version"}}},
      {"version-1", {with_u16(b, 8, u16(8) - 1), {Status::kUnsupportedVersion, 8, "header.format_version"}}},
      {"header_size+1", {with_u16(b, 10, u16(10) + 1), {Status::kBadHeaderSize, 10, "header.header_size"}}},
      {"header_size-1", {with_u16(b, 10, u16(10) - 1), {Status::kBadHeaderSize, 10, "header.header_size"}}},
      {"total_size+1", {with_u32(b, 12, kTotal + 1), {Status::kTruncated, 12, "header.total_size"}}},
      {"total_size-1", {with_u32(b, 12, kTotal - 1), {Status::kSectionOutOfRange, static_cast<int>(entry(3, 8)), "section.length"}}},
      {"total_size-1 (CRC of the full blob)", {with_u32(b, 12, kTotal - 1, false), {Status::kBadCrc, 4, "header.crc32"}}},
      {"total_size 31", {with_u32(b, 12, 31), {Status::kBadHeaderSize, 12, "header.total_size"}}},
      {"total_size above kMaxBlobBytes", {with_u32(b, 12, kMaxBlobBytes + 1), {Status::kDimensionTooLarge, 12, "header.total_size"}}},
      {"total_size 2^32-1", {with_u32(b, 12, 0xffffffffu), {Status::kDimensionTooLarge, 12, "header.total_size"}}},
      {"flags+1", {with_u32(b, 16, 1), {Status::kUnknownFlags, 16, "header.flags"}}},
      {"flags-1", {with_u32(b, 16, 0xffffffffu), {Status::kUnknownFlags, 16, "header.flags"}}},
      {"section_count+1", {with_u32(b, 20, 5), {Status::kSectionOverlap, static_cast<int>(entry(0, 4)), "section.offset"}}},
      {"section_count 0", {with_u32(b, 20, 0), {Status::kMissingSection, 20, "header.section_count"}}},
      {"section_count 17", {with_u32(b, 20, kMaxSections + 1), {Status::kTooManySections, 20, "header.section_count"}}},
      {"section_count 2^32-1", {with_u32(b, 20, 0xffffffffu), {Status::kTooManySections, 20, "header.section_count"}}},
      {"reserved0+1", {with_u32(b, 24, 1), {Status::kReservedNotZero, 24, "header.reserved"}}},
      {"reserved1-1", {with_u32(b, 28, 0xffffffffu), {Status::kReservedNotZero, 28, "header.reserved"}}},
  };
  for (const H& c : cases) expect_rejected(c.first, c.second.first, c.second.second);
  // section_count - 1 drops the last entry: with the controller last in the table, the blob
  // lacks a required section.
  std::vector<Section> s = fuzzinput::split_sections(b);
  std::rotate(s.begin(), s.begin() + 1, s.end());  // safety, layout, metadata, tvlg
  const Bytes rotated = fuzzinput::assemble_blob(s);
  BlobError error{};
  ASSERT_EQ(load(rotated, rotated.size(), &error), Status::kOk);
  expect_rejected("section_count-1", with_u32(rotated, 20, 3), {Status::kMissingSection, 20, "section table"});
}

TEST(BadBlobs, SectionTableEntriesOffByOne) {
  const Bytes b = base_blob();
  const uint32_t offsets[] = {kTvlg, kSafety, kLayout, kMeta};
  const uint32_t lengths[] = {kSafety - kTvlg, 40, 28, kTotal - kMeta};
  const char* names[] = {"tvlg", "safety", "layout", "metadata"};
  for (uint32_t i = 0; i < 4; ++i) {
    const std::string n = names[i];
    const int type_at = static_cast<int>(entry(i, 0)), off_at = static_cast<int>(entry(i, 4));
    expect_rejected(n + ".offset+1", with_u32(b, off_at, offsets[i] + 1), {Status::kSectionMisaligned, off_at, "section.offset"});
    expect_rejected(n + ".offset-1", with_u32(b, off_at, offsets[i] - 1), {Status::kSectionMisaligned, off_at, "section.offset"});
    expect_rejected(n + ".length-1", with_u32(b, entry(i, 8), lengths[i] - 1), {Status::kSectionLengthMismatch, static_cast<int>(offsets[i]), (n + ".length").c_str()});
    expect_rejected(n + ".reserved+1", with_u32(b, entry(i, 12), 1), {Status::kReservedNotZero, static_cast<int>(entry(i, 12)), "section.reserved"});
    (void)type_at;
  }
  // length + 1: the controller then overlaps the safety section (reported at the later entry);
  // safety and layout are followed by padding, so their own validators see the wrong length;
  // the metadata section then ends past total_size.
  expect_rejected("tvlg.length+1", with_u32(b, entry(0, 8), lengths[0] + 1), {Status::kSectionOverlap, static_cast<int>(entry(1, 4)), "section.offset"});
  expect_rejected("safety.length+1", with_u32(b, entry(1, 8), 41), {Status::kSectionLengthMismatch, kSafety, "safety.length"});
  expect_rejected("layout.length+1", with_u32(b, entry(2, 8), 29), {Status::kSectionLengthMismatch, kLayout, "layout.length"});
  expect_rejected("metadata.length+1", with_u32(b, entry(3, 8), lengths[3] + 1), {Status::kSectionOutOfRange, static_cast<int>(entry(3, 8)), "section.length"});
  // type +- 1: another section's type (duplicate), an unknown type, or a section read by the
  // wrong validator.
  expect_rejected("tvlg.type-1", with_u32(b, entry(0, 0), 0), {Status::kUnknownSectionType, static_cast<int>(entry(0, 0)), "section.type"});
  expect_rejected("tvlg.type+1", with_u32(b, entry(0, 0), 2), {Status::kDuplicateSection, static_cast<int>(entry(1, 0)), "section.type"});
  expect_rejected("safety.type-1", with_u32(b, entry(1, 0), 1), {Status::kDuplicateSection, static_cast<int>(entry(1, 0)), "section.type"});
  expect_rejected("layout.type+1", with_u32(b, entry(2, 0), 4), {Status::kDuplicateSection, static_cast<int>(entry(3, 0)), "section.type"});
  expect_rejected("type 7", with_u32(b, entry(3, 0), 7), {Status::kUnknownSectionType, static_cast<int>(entry(3, 0)), "section.type"});
  expect_rejected("type 2^32-1", with_u32(b, entry(2, 0), 0xffffffffu), {Status::kUnknownSectionType, static_cast<int>(entry(2, 0)), "section.type"});
}

TEST(BadBlobs, SectionPlacement) {
  const Bytes b = base_blob();
  const int safety_off = static_cast<int>(entry(1, 4)), safety_len = static_cast<int>(entry(1, 8));
  struct C {
    const char* name;
    uint32_t offset, length;
    Expect want;
  };
  const C cases[] = {
      {"overlapping the controller", kTvlg + 16, 40, {Status::kSectionOverlap, safety_off, "section.offset"}},
      {"overlapping the controller's last bytes", kSafety - 16, 40, {Status::kSectionOverlap, safety_off, "section.offset"}},
      {"inside the header", 0, 40, {Status::kSectionOverlap, safety_off, "section.offset"}},
      {"inside the table", 64, 40, {Status::kSectionOverlap, safety_off, "section.offset"}},
      {"misaligned by 4", kSafety + 4, 40, {Status::kSectionMisaligned, safety_off, "section.offset"}},
      {"misaligned by 8", kSafety + 8, 40, {Status::kSectionMisaligned, safety_off, "section.offset"}},
      {"past the end", kTotal + 16, 40, {Status::kSectionOutOfRange, safety_len, "section.length"}},
      {"starting at the end", kTotal, 40, {Status::kSectionOutOfRange, safety_len, "section.length"}},
      {"empty, starting at the end", kTotal, 0, {Status::kSectionOutOfRange, safety_len, "section.length"}},
      {"ending one past the end", kTotal - 32, 33, {Status::kSectionOutOfRange, safety_len, "section.length"}},
      {"offset + length wraps 2^32", 0xfffffff0u, 0x20, {Status::kSectionOutOfRange, safety_len, "section.length"}},
      {"length wraps 2^32", kSafety, 0xffffffffu, {Status::kSectionOutOfRange, safety_len, "section.length"}},
      {"length 2^32 - offset", kSafety, 0u - kSafety, {Status::kSectionOutOfRange, safety_len, "section.length"}},
      {"offset 2^32-16, length 16", 0xfffffff0u, 16, {Status::kSectionOutOfRange, safety_len, "section.length"}},
      {"zero length", kSafety, 0, {Status::kSectionLengthMismatch, kSafety, "safety.length"}},
      {"length below the section header", kSafety, 12, {Status::kSectionLengthMismatch, kSafety, "safety.length"}},
  };
  for (const C& c : cases) {
    Bytes t = with_u32(b, entry(1, 4), c.offset, false);
    t = with_u32(t, entry(1, 8), c.length);
    expect_rejected(std::string("safety section ") + c.name, t, c.want);
  }
}

// Builds a blob from the base sections with one payload replaced.
Bytes replace_section(uint32_t index, const Bytes& payload) {
  std::vector<Section> s = fuzzinput::split_sections(base_blob());
  s[index].second = payload;
  return fuzzinput::assemble_blob(s);
}
Bytes payload_with(uint32_t index, uint32_t at, uint32_t v) {
  Bytes p = fuzzinput::split_sections(base_blob())[index].second;
  write_u32_le(p.data() + at, v);
  return p;
}

TEST(BadBlobs, SectionsMissingOrDuplicated) {
  const std::vector<Section> s = fuzzinput::split_sections(base_blob());
  for (uint32_t drop = 0; drop < 3; ++drop) {  // the three required sections
    std::vector<Section> t = s;
    t.erase(t.begin() + drop);
    expect_rejected("without section " + std::to_string(drop), fuzzinput::assemble_blob(t),
                    {Status::kMissingSection, 20, "section table"});
  }
  std::vector<Section> dup = s;
  dup.push_back(s[1]);
  expect_rejected("safety twice", fuzzinput::assemble_blob(dup), {Status::kDuplicateSection, static_cast<int>(entry(4, 0)), "section.type"});
  std::vector<Section> many = s;
  while (many.size() < kMaxSections + 1) many.push_back({99, Bytes(16, 0)});
  expect_rejected("17 sections", fuzzinput::assemble_blob(many), {Status::kTooManySections, 20, "header.section_count"});
}

TEST(BadBlobs, DimensionsZeroOrAboveMaxima) {
  struct D {
    const char* name;
    uint32_t section, at, value;
    Expect want;
  };
  const D cases[] = {
      {"tvlg.M 0", 0, 0, 0, {Status::kDimensionZero, kTvlg, "tvlg.M"}},
      {"tvlg.T 0", 0, 4, 0, {Status::kDimensionZero, kTvlg + 4, "tvlg.T"}},
      {"tvlg.dX 0", 0, 8, 0, {Status::kDimensionZero, kTvlg + 8, "tvlg.dX"}},
      {"tvlg.dU 0", 0, 12, 0, {Status::kDimensionZero, kTvlg + 12, "tvlg.dU"}},
      {"tvlg.M 33", 0, 0, kMaxConditions + 1, {Status::kDimensionTooLarge, kTvlg, "tvlg.M"}},
      {"tvlg.T 1001", 0, 4, kMaxHorizon + 1, {Status::kDimensionTooLarge, kTvlg + 4, "tvlg.T"}},
      {"tvlg.dX 65", 0, 8, kMaxStateDim + 1, {Status::kDimensionTooLarge, kTvlg + 8, "tvlg.dX"}},
      {"tvlg.dU 9", 0, 12, kMaxActionDim + 1, {Status::kDimensionTooLarge, kTvlg + 12, "tvlg.dU"}},
      {"tvlg.M 2^32-1", 0, 0, 0xffffffffu, {Status::kDimensionTooLarge, kTvlg, "tvlg.M"}},
      {"tvlg.T 2^31", 0, 4, 0x80000000u, {Status::kDimensionTooLarge, kTvlg + 4, "tvlg.T"}},
      {"tvlg.T 4 (length no longer matches)", 0, 4, 4, {Status::kSectionLengthMismatch, kTvlg, "tvlg.length"}},
      {"tvlg.T 2 (length no longer matches)", 0, 4, 2, {Status::kSectionLengthMismatch, kTvlg, "tvlg.length"}},
      {"safety.n 0", 1, 0, 0, {Status::kDimensionZero, kSafety, "safety.n"}},
      {"safety.n 9", 1, 0, kMaxJoints + 1, {Status::kDimensionTooLarge, kSafety, "safety.n"}},
      {"safety.n 2^32-1", 1, 0, 0xffffffffu, {Status::kDimensionTooLarge, kSafety, "safety.n"}},
      {"safety.n 3", 1, 0, 3, {Status::kSectionLengthMismatch, kSafety, "safety.length"}},
      {"safety.reserved", 1, 8, 1, {Status::kReservedNotZero, kSafety + 8, "safety.reserved"}},
      {"layout.n 0", 2, 0, 0, {Status::kDimensionZero, kLayout, "layout.n"}},
      {"layout.n 9", 2, 0, kMaxJoints + 1, {Status::kDimensionTooLarge, kLayout, "layout.n"}},
      {"layout.P 9", 2, 4, kMaxPoints + 1, {Status::kDimensionTooLarge, kLayout + 4, "layout.P"}},
      {"layout.P 2^32-1", 2, 4, 0xffffffffu, {Status::kDimensionTooLarge, kLayout + 4, "layout.P"}},
      {"layout.dX 11", 2, 8, 11, {Status::kStateDimMismatch, kLayout + 8, "layout.dX"}},
      {"layout.reserved", 2, 12, 1, {Status::kReservedNotZero, kLayout + 12, "layout.reserved"}},
      {"metadata.M 0", 3, 0, 0, {Status::kDimensionZero, kMeta, "metadata.M"}},
      {"metadata.M 33", 3, 0, kMaxConditions + 1, {Status::kDimensionTooLarge, kMeta, "metadata.M"}},
      {"metadata.P 9", 3, 4, kMaxPoints + 1, {Status::kDimensionTooLarge, kMeta + 4, "metadata.P"}},
      {"metadata.T 0", 3, 8, 0, {Status::kDimensionZero, kMeta + 8, "metadata.T"}},
      {"metadata.T 1001", 3, 8, kMaxHorizon + 1, {Status::kDimensionTooLarge, kMeta + 8, "metadata.T"}},
      {"metadata.reserved", 3, 12, 1, {Status::kReservedNotZero, kMeta + 12, "metadata.reserved"}},
  };
  for (const D& d : cases) expect_rejected(d.name, replace_section(d.section, payload_with(d.section, d.at, d.value)), d.want);
}

// Sections that are each valid but disagree with each other.
TEST(BadBlobs, SectionsInconsistent) {
  auto sections = [](uint32_t m, uint32_t t, uint32_t n, uint32_t p) {
    return fuzzinput::split_sections(host::write_blob(fuzzinput::small_spec(m, t, n, p, 7)));
  };
  const std::vector<Section> base = sections(2, 3, 2, 1);
  auto mix = [&](uint32_t index, const Section& other) {
    std::vector<Section> s = base;
    s[index] = other;
    return fuzzinput::assemble_blob(s);
  };
  expect_rejected("metadata T 4 vs tvlg T 3", mix(3, sections(2, 4, 2, 1)[3]), {Status::kHorizonMismatch, kMeta + 8, "metadata.T"});
  expect_rejected("tvlg T 2 vs metadata T 3", mix(0, sections(2, 2, 2, 1)[0]), {Status::kHorizonMismatch, kAny, "metadata.T"});
  expect_rejected("metadata M 3 vs tvlg M 2", mix(3, sections(3, 3, 2, 1)[3]), {Status::kConditionCountMismatch, kAny, "metadata.M"});
  expect_rejected("metadata P 2 vs layout P 1", mix(3, sections(2, 3, 2, 2)[3]), {Status::kPointCountMismatch, kAny, "metadata.P"});
  expect_rejected("safety n 3 vs layout n 2", mix(1, sections(2, 3, 3, 1)[1]), {Status::kJointCountMismatch, kAny, "layout.n"});
  // layout n = 3, P = 0: dX = 6 while the controller has dU = 2, dX = 10; safety n = 3 too.
  std::vector<Section> s = base;
  s[1] = sections(1, 1, 3, 0)[1];
  s[2] = sections(1, 1, 3, 0)[2];
  s.pop_back();  // no metadata: 3 entries, the controller at 80
  expect_rejected("tvlg dU 2 vs n 3", fuzzinput::assemble_blob(s), {Status::kActionDimMismatch, 80 + 12, "tvlg.dU"});
  // layout n = 2, P = 2: dX = 16 while the controller has dX = 10.
  s = base;
  s[2] = sections(1, 1, 2, 2)[2];
  s.pop_back();
  expect_rejected("tvlg dX 10 vs layout dX 16", fuzzinput::assemble_blob(s), {Status::kStateDimMismatch, 80 + 8, "tvlg.dX"});
}

TEST(BadBlobs, NonFiniteValues) {
  const Bytes b = base_blob();
  const uint32_t block1 = kTvlg + 16 + 4 * kStepFloats;  // condition 0, t = 1
  struct F {
    const char* name;
    uint32_t at;
    const char* field;
  };
  const F fields[] = {
      {"K_t first", kTvlg + 16, "tvlg.K_t"},
      {"K_t last of the last block", kTvlg + 16 + 4 * (5 * kStepFloats + 19), "tvlg.K_t"},
      {"k_t", block1 + 4 * 20, "tvlg.k_t"},
      {"k_t second", block1 + 4 * 21, "tvlg.k_t"},
      {"L_t diagonal", block1 + 4 * 22, "tvlg.L_t"},
      {"L_t below the diagonal", block1 + 4 * 24, "tvlg.L_t"},
      {"safety.lower", kSafety + 16, "safety.lower"},
      {"safety.upper", kSafety + 16 + 4 * 3, "safety.upper"},
      {"safety.max_increment", kSafety + 16 + 4 * 4, "safety.max_increment"},
      {"layout.offsets", kLayout + 16 + 4 * 2, "layout.offsets"},
      {"metadata target", kMeta + 16 + 4 * 5, "metadata.records"},
      {"metadata attitude", kMeta + 16 + 4 * 7, "metadata.records"},
  };
  const float values[] = {kNaN, kInf, -kInf, -kNaN};
  const char* value_names[] = {"NaN", "+Inf", "-Inf", "-NaN"};
  for (const F& f : fields) {
    for (int v = 0; v < 4; ++v) {
      expect_rejected(std::string(f.name) + " = " + value_names[v], with_float(b, f.at, values[v]),
                      {Status::kNonFiniteValue, static_cast<int>(f.at), f.field});
    }
  }
  // A signalling NaN and the largest-exponent pattern with a payload.
  expect_rejected("K_t = sNaN", with_u32(b, kTvlg + 16, 0x7f800001u), {Status::kNonFiniteValue, kTvlg + 16, "tvlg.K_t"});
  expect_rejected("k_t = 0xffffffff", with_u32(b, block1 + 80, 0xffffffffu), {Status::kNonFiniteValue, static_cast<int>(block1 + 80), "tvlg.k_t"});
}

TEST(BadBlobs, ValuesOutOfRange) {
  const Bytes b = base_blob();
  const uint32_t l0 = kTvlg + 16 + 4 * 22;  // L_t of condition 0, t = 0: (0,0) (0,1) (1,0) (1,1)
  expect_rejected("L_t diagonal 0", with_float(b, l0, 0.0f), {Status::kNonPositiveCholesky, static_cast<int>(l0), "tvlg.L_t diagonal"});
  expect_rejected("L_t diagonal -0", with_float(b, l0, -0.0f), {Status::kNonPositiveCholesky, static_cast<int>(l0), "tvlg.L_t diagonal"});
  expect_rejected("L_t diagonal -1e-3", with_float(b, l0 + 12, -1e-3f), {Status::kNonPositiveCholesky, static_cast<int>(l0 + 12), "tvlg.L_t diagonal"});
  expect_rejected("L_t upper triangle", with_float(b, l0 + 4, 1e-6f), {Status::kNonZeroUpperTriangle, static_cast<int>(l0 + 4), "tvlg.L_t upper"});
  expect_rejected("L_t upper triangle -0 is zero", with_float(with_float(b, l0 + 4, -0.0f), l0, 0.0f), {Status::kNonPositiveCholesky, static_cast<int>(l0), "tvlg.L_t diagonal"});
  const uint32_t lower = kSafety + 16, upper = lower + 8, inc = upper + 8;
  expect_rejected("lower > upper", with_float(b, lower + 4, 10.0f), {Status::kBadJointLimits, static_cast<int>(lower + 4), "safety.lower"});
  expect_rejected("max_increment 0", with_float(b, inc, 0.0f), {Status::kNonPositiveIncrement, static_cast<int>(inc), "safety.max_increment"});
  expect_rejected("max_increment -0", with_float(b, inc, -0.0f), {Status::kNonPositiveIncrement, static_cast<int>(inc), "safety.max_increment"});
  expect_rejected("max_increment -0.1", with_float(b, inc + 4, -0.1f), {Status::kNonPositiveIncrement, static_cast<int>(inc + 4), "safety.max_increment"});
  // lower == upper is allowed (a locked joint).
  BlobError error{};
  const Bytes locked = with_float(b, upper, read_u32_le(b.data() + lower) == 0 ? 0.0f : -3.0f);
  EXPECT_EQ(load(locked, locked.size(), &error), Status::kOk) << error.field;
}

// The number of crafted inputs this process checked, printed when it ends (run the binary
// without a filter to count the whole suite).
class CountReport : public ::testing::Environment {
 public:
  void TearDown() override { std::printf("crafted bad blobs checked: %d\n", g_crafted); }
};
const ::testing::Environment* const kCountReport = ::testing::AddGlobalTestEnvironment(new CountReport);

}  // namespace
}  // namespace gpsplace
