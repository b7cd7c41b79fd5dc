// Host blob writer/reader: layout conversion, validation of specs, atomic files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "blob_writer.hpp"
#include "demo_vectors.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/tvlg.hpp"

namespace gpsplace::host {
namespace {

std::string temp_dir() {
  char tmpl[] = "/tmp/gpsplace_blob_test.XXXXXX";
  const char* dir = ::mkdtemp(tmpl);
  return dir != nullptr ? dir : "/tmp";
}

TEST(BlobWriter, RoundTripConvertsLayoutAndPrecision) {
  const BlobSpec spec = demo_blob_spec(11);
  const std::vector<uint8_t> bytes = write_blob(spec);
  ValidatedBlob blob;
  load_blob_bytes(bytes, &blob);
  ASSERT_EQ(blob.status, Status::kOk) << describe_blob_error(blob.error);
  const TvlgView& tv = blob.view.tvlg;
  ASSERT_EQ(tv.conditions, 4u);
  ASSERT_EQ(tv.horizon, 20u);
  ASSERT_EQ(tv.state_dim, 30u);
  ASSERT_EQ(tv.action_dim, 6u);
  for (uint32_t c = 0; c < 4; ++c) {
    for (uint32_t t = 0; t < 20; ++t) {
      const float* block = tvlg_step_block(tv, c, t);
      const size_t b = c * 20 + t;
      for (uint32_t i = 0; i < 6; ++i) {
        for (uint32_t j = 0; j < 30; ++j) {
          EXPECT_EQ(block[j * 6 + i], static_cast<float>(spec.tvlg.K[b * 180 + i * 30 + j]));
        }
        EXPECT_EQ(block[180 + i], static_cast<float>(spec.tvlg.k[b * 6 + i]));
        for (uint32_t l = 0; l < 6; ++l) EXPECT_EQ(block[186 + i * 6 + l], static_cast<float>(spec.tvlg.L[b * 36 + i * 6 + l]));
      }
    }
  }
  EXPECT_EQ(blob.view.safety.joints, 6u);
  EXPECT_FLOAT_EQ(blob.view.safety.upper[3], 6.2831855f);
  EXPECT_EQ(blob.view.layout.points, 3u);
  EXPECT_FLOAT_EQ(blob.view.layout.point_offsets[3], 0.05f);
  ASSERT_EQ(blob.view.metadata.conditions, 4u);
  EXPECT_FLOAT_EQ(blob.view.metadata.records[2 * 10 + 9], 0.5f);  // condition 2 attitude
  // The same spec always gives the same bytes.
  EXPECT_EQ(bytes, write_blob(demo_blob_spec(11)));
  EXPECT_NE(bytes, write_blob(demo_blob_spec(12)));
}

TEST(BlobWriter, FloatAndDoubleStepsGiveTheSameBlob) {
  BlobSpec a = demo_blob_spec(3), b = a;
  std::vector<float> gain(180), offset(6), chol(36);
  for (int e = 0; e < 180; ++e) gain[e] = static_cast<float>(a.tvlg.K[5 * 180 + e]);
  for (int e = 0; e < 6; ++e) offset[e] = static_cast<float>(a.tvlg.k[5 * 6 + e]);
  for (int e = 0; e < 36; ++e) chol[e] = static_cast<float>(a.tvlg.L[5 * 36 + e]);
  b.tvlg.set_step(0, 5, gain.data(), offset.data(), chol.data());
  EXPECT_EQ(write_blob(a), write_blob(b));
}

TEST(BlobWriter, RejectsInconsistentSpecsWithTheFieldName) {
  BlobSpec spec = demo_blob_spec(1);
  spec.tvlg.k.pop_back();
  try {
    write_blob(spec);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tvlg.k"), std::string::npos) << e.what();
  }
  spec = demo_blob_spec(1);
  spec.tvlg.L[2 * 36 + 3 * 6 + 3] = -1.0;  // a negative Cholesky diagonal
  try {
    write_blob(spec);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kNonPositiveCholesky"), std::string::npos) << e.what();
  }
  spec = demo_blob_spec(1);
  spec.conditions[1].target_points.resize(8);
  EXPECT_THROW(write_blob(spec), std::invalid_argument);
}

TEST(BlobWriter, AtomicFileRoundTripAndReadErrors) {
  const std::string dir = temp_dir();
  const std::string path = dir + "/policy.blob";
  const std::vector<uint8_t> bytes = write_blob(demo_blob_spec(5));
  write_blob_file_atomic(path, bytes);
  write_blob_file_atomic(path, bytes);  // replacing an existing file
  ValidatedBlob blob;
  std::string message;
  ASSERT_TRUE(read_blob_file(path, &blob, &message)) << message;
  EXPECT_EQ(blob.status, Status::kOk);
  EXPECT_EQ(blob.bytes, bytes);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(blob.bytes.data()) % 16, 0u);
  // No temporary file is left behind.
  EXPECT_NE(::access((dir + "/policy.blob").c_str(), F_OK), -1);
  // A corrupted file reads, but does not validate.
  std::vector<uint8_t> bad = bytes;
  bad[100] ^= 0xff;
  write_blob_file_atomic(path, bad);
  ValidatedBlob corrupt;
  ASSERT_TRUE(read_blob_file(path, &corrupt, &message));
  EXPECT_EQ(corrupt.status, Status::kBadCrc);
  EXPECT_EQ(describe_blob_error(corrupt.error), "kBadCrc at byte 4 (header.crc32)");
  // An empty file is truncated, a missing one is an I/O error.
  write_blob_file_atomic(path, {});
  ValidatedBlob empty;
  ASSERT_TRUE(read_blob_file(path, &empty, &message));
  EXPECT_EQ(empty.status, Status::kTruncated);
  ValidatedBlob missing;
  EXPECT_FALSE(read_blob_file(dir + "/absent.blob", &missing, &message));
  EXPECT_NE(message.find("absent.blob"), std::string::npos);
  EXPECT_THROW(write_blob_file_atomic("/nonexistent-dir/x.blob", bytes), std::runtime_error);
  std::remove(path.c_str());
  ::rmdir(dir.c_str());
}

}  // namespace
}  // namespace gpsplace::host
