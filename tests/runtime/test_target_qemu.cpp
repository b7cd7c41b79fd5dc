// Host vs Cortex-M4F bit identity: the same blob and replay input through the host runtime and
// through the replay image in QEMU must give the same 64-bit output hash.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>

#include "blob_writer.hpp"
#include "demo_vectors.hpp"
#include "firmware/targets/mps2-an386/board.hpp"
#include "gpsplace/replay.hpp"
#include "qemu_runner.hpp"

namespace gpsplace::host {
namespace {

struct Files {
  std::string dir, blob, replay;
  ~Files() {
    std::remove(blob.c_str());
    std::remove(replay.c_str());
    ::rmdir(dir.c_str());
  }
};

void check_bit_identical(const BlobSpec& spec, uint64_t seed) {
  char tmpl[] = "/tmp/gpsplace_qemu_test.XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  Files files{tmpl, std::string(tmpl) + "/policy.blob", std::string(tmpl) + "/frames.replay"};
  const std::vector<uint8_t> blob_bytes = write_blob(spec);
  const std::vector<uint8_t> replay = demo_replay_input(spec.tvlg.conditions, spec.tvlg.horizon,
                                                        spec.layout.joints, seed);
  write_blob_file_atomic(files.blob, blob_bytes);
  write_blob_file_atomic(files.replay, replay);

  ValidatedBlob blob;
  load_blob_bytes(blob_bytes, &blob);
  ASSERT_EQ(blob.status, Status::kOk);
  alignas(16) uint8_t arena_memory[1024];
  Arena arena;
  arena_init(&arena, arena_memory, sizeof arena_memory);
  ReplayResult host;
  ASSERT_EQ(replay_run(blob.view, loop_default_params(), replay.data(), replay.size(), &arena, &host), Status::kOk);
  EXPECT_EQ(host.faults > 0, true);

  const QemuRun run = run_qemu_image(default_firmware_image_dir() + "/gpsplace_replay.elf",
                                     {{files.blob, board::kBlobAddress}, {files.replay, board::kReplayAddress}}, 60);
  ASSERT_TRUE(run.launched) << run.error;
  ASSERT_EQ(run.exit_code, 0) << run.output << run.error;
  ReplayLine target;
  ASSERT_TRUE(parse_replay_line(run.output, &target)) << run.output;
  EXPECT_EQ(target.blob_status, "kOk");
  EXPECT_EQ(target.replay_status, "kOk");
  EXPECT_EQ(target.frames, host.frames);
  EXPECT_EQ(target.setpoints, host.new_setpoints);
  EXPECT_EQ(target.faults, host.faults);
  EXPECT_EQ(target.hash, host.hash) << std::hex << "target " << target.hash << " host " << host.hash;
}

TEST(TargetQemu, ReplayIsBitIdenticalForUr10Dims) { check_bit_identical(demo_blob_spec(2024), 7); }

TEST(TargetQemu, ReplayIsBitIdenticalForTheGenericActionDim) {
  check_bit_identical(demo_blob_spec(99, 4, 2), 8);  // dU = 4: the non-VMLA-kernel path
}

TEST(TargetQemu, InvalidBlobIsReportedByTheImage) {
  char tmpl[] = "/tmp/gpsplace_qemu_test.XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  Files files{tmpl, std::string(tmpl) + "/bad.blob", std::string(tmpl) + "/none"};
  std::vector<uint8_t> bytes = write_blob(demo_blob_spec(1));
  bytes[200] ^= 1;
  write_blob_file_atomic(files.blob, bytes);
  const QemuRun run = run_qemu_image(default_firmware_image_dir() + "/gpsplace_replay.elf",
                                     {{files.blob, board::kBlobAddress}}, 60);
  ASSERT_TRUE(run.launched) << run.error;
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("blob=kBadCrc offset=4 field=header.crc32"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace gpsplace::host
