// HIL episodes end to end. A tiny controller is trained once (1 GPS iteration, 2 samples per
// condition) and then run: in software (run_tvlg_episode), through the host runtime and through
// the Cortex-M4F image under QEMU. The setpoints and the placement error must be bit-identical;
// injected corruption must be rejected by the CRC and counted; dropped or delayed frames and a
// NaN sensor frame must fault the controller, which then holds and never commands a setpoint
// outside the blob's limits; a blob with another identity is refused at hello.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "blob/blob_writer.hpp"
#include "blob/qemu_runner.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/crc32.hpp"
#include "gpsplace/loop.hpp"
#include "hil/hil_episode.hpp"
#include "hil/runtime_process.hpp"
#include "sim/plant.hpp"
#include "train/lg_trainer.hpp"
#include "train/rollout.hpp"
#include "train/train_config.hpp"

namespace gpsplace::hil {
namespace {

struct Trained {
  host::TrainConfig config;
  std::string blob_path;
  std::string other_blob_path;  // same controller with one gain changed: another identity
  host::ValidatedBlob blob;
};

Trained* g_trained = nullptr;

class HilEpisodeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (g_trained != nullptr) return;
    auto t = std::make_unique<Trained>();
    t->config = host::default_train_config("peg");
    t->config.iterations = 1;
    t->config.samples_per_condition = 2;
    t->config.threads = 2;
    t->config.seed = 3;
    const host::TrainResult r = host::train_lg(t->config, {});
    ASSERT_TRUE(r.error.empty()) << r.error;
    t->blob_path = ::testing::TempDir() + "hil_test_peg.blob";
    host::write_blob_file_atomic(t->blob_path, r.blob);
    host::load_blob_bytes(r.blob, &t->blob);
    ASSERT_EQ(t->blob.status, Status::kOk);
    // Another valid blob: change one float of the controller and fix the CRC.
    std::vector<uint8_t> other = r.blob;
    uint32_t at = 0;
    for (uint32_t i = 0; i < t->blob.view.section_count; ++i) {
      if (t->blob.view.sections[i].type == kSectionTvlgController) at = t->blob.view.sections[i].offset + kSectionHeaderSize;
    }
    ASSERT_GT(at, 0u);
    other[at + 2] ^= 0x01;
    write_u32_le(other.data() + header_offset::kCrc,
                 crc32_update(0, other.data() + kBlobCrcStart, other.size() - kBlobCrcStart));
    host::ValidatedBlob check;
    host::load_blob_bytes(other, &check);
    ASSERT_EQ(check.status, Status::kOk);
    t->other_blob_path = ::testing::TempDir() + "hil_test_peg_other.blob";
    host::write_blob_file_atomic(t->other_blob_path, other);
    g_trained = t.release();
  }

  void SetUp() override { ASSERT_NE(g_trained, nullptr) << "training the test controller failed"; }

  static bool qemu_available(std::string* why) {
    if (host::find_qemu_system_arm().empty()) {
      *why = "qemu-system-arm not installed";
      return false;
    }
    std::ifstream image(default_hil_image_path());
    if (!image) {
      *why = "no firmware image " + default_hil_image_path();
      return false;
    }
    return true;
  }

  // The software reference: the evaluator's episode through the runtime library.
  static host::Rollout sil(int condition, uint64_t seed, bool noise) {
    sim::Plant plant(g_trained->config.plant, g_trained->config.task);
    host::EpisodeStart start;
    start.condition = condition;
    return host::run_tvlg_episode(plant, g_trained->blob.view, start, static_cast<uint32_t>(condition), noise,
                                  host::episode_seed(seed, 0, condition, 0));
  }

  static double sil_error_cm(int condition, uint64_t seed, bool noise) {
    return 100.0 * sil(condition, seed, noise).final_metrics.placement_error_m;
  }

  static HilOptions options(RuntimeKind runtime, int condition, uint64_t seed, bool noise) {
    HilOptions o;
    o.runtime = runtime;
    o.blob_path = g_trained->blob_path;
    o.condition = condition;
    o.seed = seed;
    o.noise = noise;
    return o;
  }

  static HilReport run(const HilOptions& o) {
    return run_hil_episode(g_trained->config.plant, g_trained->config.task, o);
  }

  static void expect_bit_identical(const HilReport& hil, const host::Rollout& ref) {
    ASSERT_EQ(hil.setpoints.rows(), ref.setpoints.rows());
    ASSERT_EQ(hil.setpoints.cols(), ref.setpoints.cols());
    for (Eigen::Index t = 0; t < ref.setpoints.rows(); ++t) {
      for (Eigen::Index j = 0; j < ref.setpoints.cols(); ++j) {
        ASSERT_EQ(hil.setpoints(t, j), ref.setpoints(t, j)) << "step " << t << " joint " << j;
      }
    }
    EXPECT_EQ(hil.placement_error_cm, 100.0 * ref.final_metrics.placement_error_m);
  }

  // Rows t >= from all equal row from - 1: the controller held its last safe setpoint.
  static void expect_held_from(const HilReport& r, int from) {
    ASSERT_GT(from, 0);
    for (int t = from; t < r.setpoints.rows(); ++t) {
      for (int j = 0; j < r.setpoints.cols(); ++j) {
        ASSERT_EQ(r.setpoints(t, j), r.setpoints(from - 1, j)) << "step " << t;
      }
      EXPECT_EQ(r.setpoint_flags(t, 0) & kLinkSetpointNew, 0) << "step " << t;
    }
  }

  static int first_held_step(const HilReport& r) {
    for (int t = 0; t < r.setpoint_flags.rows(); ++t) {
      if ((r.setpoint_flags(t, 0) & kLinkSetpointNew) == 0) return t;
    }
    return -1;
  }
};

TEST_F(HilEpisodeTest, HostRuntimeIsBitIdenticalToTheSoftwareEpisode) {
  const HilReport r = run(options(RuntimeKind::kHost, 1, 7, true));
  expect_bit_identical(r, sil(1, 7, true));
  EXPECT_EQ(r.ticks, 20);
  EXPECT_EQ(r.status.counters.control_ticks, 20u);
  EXPECT_EQ(r.status.counters.frames_rejected, 0u);
  EXPECT_EQ(r.status.counters.faults, 0u);
  EXPECT_EQ(r.setpoint_limit_violations, 0u);
  EXPECT_EQ(r.status.loop_state, static_cast<uint8_t>(LoopState::kDone));
}

TEST_F(HilEpisodeTest, QemuRuntimeWithCorruptedFramesIsBitIdenticalToTheSoftwareEpisode) {
  std::string why;
  if (!qemu_available(&why)) GTEST_SKIP() << why;
  HilOptions o = options(RuntimeKind::kQemu, 2, 7, true);
  o.faults = parse_fault_plan("corrupt=0.2,seed=5");
  o.watchdog_ms = 2000;  // generous: QEMU shares two cores with the rest of the suite
  const HilReport r = run(o);
  // Every corrupted frame was rejected by its CRC on the Cortex-M4F, resent and then answered:
  // the episode is the software one bit for bit.
  expect_bit_identical(r, sil(2, 7, true));
  EXPECT_GT(r.injected.corrupted, 0u);
  EXPECT_EQ(r.status.counters.rejected_crc, r.injected.corrupted);
  EXPECT_EQ(r.status.counters.frames_rejected, r.injected.corrupted);
  EXPECT_EQ(r.status.counters.timeouts, 0u);
  EXPECT_EQ(r.setpoint_limit_violations, 0u);
}

TEST_F(HilEpisodeTest, CorruptedFramesAreRejectedByTheCrcAndCounted) {
  HilOptions o = options(RuntimeKind::kHost, 0, 11, false);
  o.faults = parse_fault_plan("corrupt=0.3,seed=9");
  // A resend only for a frame that got no answer: the resend timeout is long enough that a
  // loaded machine (or the sanitizer build) stalling the processes does not cause one, and the
  // watchdog outlasts several corrupted frames in a row.
  o.resend_ms = 200;
  o.watchdog_ms = 2000;
  const HilReport r = run(o);
  EXPECT_GT(r.injected.corrupted, 2u);
  EXPECT_EQ(r.status.counters.rejected_crc, r.injected.corrupted);
  EXPECT_EQ(r.status.counters.frames_rejected, r.injected.corrupted);
  EXPECT_EQ(r.resends, r.injected.corrupted);
  EXPECT_EQ(r.status.counters.faults, 0u);
  EXPECT_EQ(r.setpoint_limit_violations, 0u);
  expect_bit_identical(r, sil(0, 11, false));
}

TEST_F(HilEpisodeTest, DroppedFramesTimeOutAndTheControllerHolds) {
  HilOptions o = options(RuntimeKind::kHost, 3, 2, true);
  o.faults = parse_fault_plan("drop=0.3,seed=1");  // the first frame gets through: something to hold
  // A dropped frame is a timeout: the resend comes long after the watchdog. Both margins are
  // wide because the watchdog runs on host time: with 30 ms, a scheduling stall on a loaded
  // machine under the sanitizers timed the first frame out too.
  o.watchdog_ms = 200;
  o.resend_ms = 500;
  const HilReport r = run(o);
  EXPECT_GT(r.injected.dropped, 0u);
  EXPECT_EQ(r.status.counters.timeouts, 1u);  // then it stays in fault until re-armed
  EXPECT_EQ(r.status.counters.faults, 1u);
  EXPECT_EQ(r.faults_reported, 1u);
  EXPECT_EQ(r.status.loop_state, static_cast<uint8_t>(LoopState::kFault));
  EXPECT_EQ(r.status.fault_reason, static_cast<uint8_t>(Status::kSensorTimeout));
  EXPECT_EQ(r.setpoint_limit_violations, 0u);
  const int held = first_held_step(r);
  ASSERT_GT(held, 0) << "the first frame was dropped: no safe setpoint to hold";
  expect_held_from(r, held);
  EXPECT_EQ(r.ticks, 20);
}

TEST_F(HilEpisodeTest, DelayedFramesTimeOutAndTheControllerHolds) {
  HilOptions o = options(RuntimeKind::kHost, 0, 4, false);
  // A delayed frame comes after the watchdog has run out; wide margins as above.
  o.faults = parse_fault_plan("delay_ms=500,delay_p=0.2,seed=3");
  o.watchdog_ms = 200;
  const HilReport r = run(o);
  EXPECT_GT(r.injected.delayed, 0u);
  EXPECT_EQ(r.status.counters.timeouts, 1u);
  EXPECT_EQ(r.status.counters.faults, 1u);
  EXPECT_EQ(r.setpoint_limit_violations, 0u);
  const int held = first_held_step(r);
  ASSERT_GT(held, 0);
  expect_held_from(r, held);
}

TEST_F(HilEpisodeTest, ANanSensorFrameDrivesTheControllerToFault) {
  HilOptions o = options(RuntimeKind::kHost, 1, 5, false);
  o.faults = parse_fault_plan("nan_at=6");
  const HilReport r = run(o);
  EXPECT_EQ(r.status.counters.faults, 1u);
  EXPECT_EQ(r.status.counters.timeouts, 0u);
  EXPECT_EQ(r.status.fault_reason, static_cast<uint8_t>(Status::kSensorNonFinite));
  EXPECT_EQ(first_held_step(r), 6);
  expect_held_from(r, 6);
  EXPECT_EQ(r.setpoint_limit_violations, 0u);
  const host::Rollout ref = sil(1, 5, false);
  for (int t = 0; t < 6; ++t) {
    for (int j = 0; j < ref.setpoints.cols(); ++j) ASSERT_EQ(r.setpoints(t, j), ref.setpoints(t, j));
  }
}

TEST_F(HilEpisodeTest, ABlobWithAnotherIdentityIsRefusedAtHello) {
  HilOptions o = options(RuntimeKind::kHost, 0, 1, false);
  o.runtime_blob_path = g_trained->other_blob_path;
  try {
    run(o);
    FAIL() << "the episode ran with a mismatched blob";
  } catch (const HilError& e) {
    EXPECT_NE(std::string(e.what()).find("blob identity mismatch"), std::string::npos) << e.what();
  }
}

TEST_F(HilEpisodeTest, MissingEmulatorOrImageFailsWithAClearMessage) {
  HilOptions o = options(RuntimeKind::kQemu, 0, 1, false);
  o.image_path = "/nonexistent/gpsplace_hil.elf";
  try {
    run(o);
    FAIL();
  } catch (const RuntimeStartError& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.find("firmware image not found: /nonexistent/gpsplace_hil.elf") != std::string::npos ||
                what.find("qemu-system-arm not found") != std::string::npos)
        << what;
  }
  o.image_path.clear();
  o.qemu_path = "/nonexistent/qemu-system-arm";
  try {
    run(o);
    FAIL();
  } catch (const RuntimeStartError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/qemu-system-arm"), std::string::npos) << e.what();
  }
}

std::string run_cli(const std::string& args, int* exit_code) {
  const std::string out_path = ::testing::TempDir() + "hil_cli_out.txt";
  const std::string cmd = std::string(GPSPLACE_CLI) + " " + args + " >" + out_path + " 2>&1";
  const int rc = std::system(cmd.c_str());
  *exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(out_path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST_F(HilEpisodeTest, CliTraceAndErrorEqualThoseOfEval) {
  std::string why;
  const std::string runtime = qemu_available(&why) ? "qemu" : "host";
  const std::string dir = ::testing::TempDir();
  int rc = 0;
  const std::string eval_out = run_cli("eval --blob " + g_trained->blob_path +
                                           " --task peg --condition 3 --seed 9 --json --trace " + dir + "eval_trace.csv",
                                       &rc);
  ASSERT_EQ(rc, 0) << eval_out;
  const std::string hil_out = run_cli("hil --blob " + g_trained->blob_path + " --task peg --condition 3 --seed 9 --runtime " +
                                          runtime + " --json --trace " + dir + "hil_trace.csv",
                                      &rc);
  ASSERT_EQ(rc, 0) << hil_out;
  const std::string eval_trace = read_file(dir + "eval_trace.csv");
  EXPECT_FALSE(eval_trace.empty());
  EXPECT_EQ(read_file(dir + "hil_trace.csv"), eval_trace);
  const auto e = nlohmann::json::parse(eval_out);
  const auto h = nlohmann::json::parse(hil_out);
  EXPECT_EQ(h["placement_error_cm"].get<double>(), e["runs"][0]["placement_error_cm"].get<double>());
  EXPECT_EQ(h["success"].get<bool>(), e["runs"][0]["success"].get<bool>());
  for (const char* key : {"ticks", "frames_sent", "frames_dropped_injected", "frames_corrupted_injected",
                          "frames_rejected", "timeouts", "faults", "setpoint_limit_violations"}) {
    EXPECT_TRUE(h.contains(key)) << key;
  }
  EXPECT_EQ(h["ticks"].get<int>(), 20);
  EXPECT_EQ(h["setpoint_limit_violations"].get<int>(), 0);
  EXPECT_EQ(h["runtime"].get<std::string>(), runtime);
}

TEST_F(HilEpisodeTest, CliRefusesAMismatchedBlobAndBadFaultSpecs) {
  int rc = 0;
  std::string out = run_cli("hil --blob " + g_trained->blob_path + " --runtime-blob " + g_trained->other_blob_path +
                                " --task peg --condition 0 --runtime host --json",
                            &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("blob identity mismatch"), std::string::npos) << out;
  out = run_cli("hil --blob " + g_trained->blob_path + " --task peg --condition 0 --faults drop=2", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("drop=2"), std::string::npos) << out;
  out = run_cli("hil --blob " + g_trained->blob_path + " --task peg --condition 9", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("condition 9"), std::string::npos) << out;
}

}  // namespace
}  // namespace gpsplace::hil
