// `gpsplace demo --out DIR`: writes a deterministic demo blob (stable random TVLG controller,
// UR10 dimensions) and golden sensor frames, replays them through the host runtime and through
// the Cortex-M4F image in QEMU (files placed with -device loader), and reports whether the two
// output hashes are bit-identical. Exit 0 identical, 1 different or QEMU unavailable, 2 bad usage.
#include <CLI/CLI.hpp>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "blob_writer.hpp"
#include "demo_vectors.hpp"
#include "firmware/targets/mps2-an386/board.hpp"
#include "gpsplace/replay.hpp"
#include "qemu_runner.hpp"

namespace gpsplace::cli {

int run_demo(int argc, char** argv) {
  CLI::App app{"Run a demo blob on the host runtime and on the Cortex-M4F in QEMU; compare outputs", "gpsplace demo"};
  std::string out_dir;
  uint64_t seed = 2024;
  std::string image = host::default_firmware_image_dir() + "/gpsplace_replay.elf";
  int timeout = 60;
  app.add_option("--out", out_dir, "output directory (created)")->required();
  app.add_option("--seed", seed, "seed of the demo controller and frames");
  app.add_option("--image", image, "replay image for qemu-system-arm");
  app.add_option("--timeout", timeout, "QEMU time limit in seconds")->check(CLI::Range(1, 3600));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "gpsplace demo: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
    return 2;
  }
  const std::string blob_path = out_dir + "/demo.blob";
  const std::string replay_path = out_dir + "/golden_frames.replay";
  host::BlobSpec spec = host::demo_blob_spec(seed);
  std::vector<uint8_t> blob_bytes, replay;
  try {
    blob_bytes = host::write_blob(spec);
    replay = host::demo_replay_input(spec.tvlg.conditions, spec.tvlg.horizon, spec.layout.joints, seed);
    host::write_blob_file_atomic(blob_path, blob_bytes);
    host::write_blob_file_atomic(replay_path, replay);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace demo: %s\n", e.what());
    return 1;
  }
  std::printf("blob      %s (%zu bytes, M=%u T=%u dX=%u dU=%u)\n", blob_path.c_str(), blob_bytes.size(),
              spec.tvlg.conditions, spec.tvlg.horizon, spec.tvlg.state_dim, spec.tvlg.action_dim);
  std::printf("frames    %s (%zu bytes)\n", replay_path.c_str(), replay.size());

  host::ValidatedBlob blob;
  host::load_blob_bytes(blob_bytes, &blob);
  alignas(16) static uint8_t arena_memory[4096];
  Arena arena;
  arena_init(&arena, arena_memory, sizeof arena_memory);
  ReplayResult host_result;
  const Status host_status =
      replay_run(blob.view, loop_default_params(), replay.data(), replay.size(), &arena, &host_result);
  if (blob.status != Status::kOk || host_status != Status::kOk) {
    std::fprintf(stderr, "gpsplace demo: host replay failed: %s\n", status_name(host_status));
    return 1;
  }
  std::printf("host      frames=%u setpoints=%u faults=%u hash=%016" PRIx64 "\n", host_result.frames,
              host_result.new_setpoints, host_result.faults, host_result.hash);

  const host::QemuRun run = host::run_qemu_image(
      image, {{blob_path, board::kBlobAddress}, {replay_path, board::kReplayAddress}}, timeout);
  if (!run.launched) {
    std::fprintf(stderr, "gpsplace demo: %s\n", run.error.c_str());
    return 1;
  }
  host::ReplayLine target;
  const bool parsed = host::parse_replay_line(run.output, &target);
  if (!parsed || run.exit_code != 0) {
    std::fprintf(stderr, "gpsplace demo: the QEMU image failed (exit %d) %s\n%s", run.exit_code, run.error.c_str(),
                 run.output.c_str());
    return 1;
  }
  std::printf("qemu      frames=%u setpoints=%u faults=%u hash=%016" PRIx64 "\n", target.frames, target.setpoints,
              target.faults, target.hash);
  const bool identical = target.hash == host_result.hash && target.frames == host_result.frames;
  std::printf("bit-identical: %s\n", identical ? "yes" : "NO");
  nlohmann::json report = {{"seed", seed},
                           {"blob", blob_path},
                           {"frames_file", replay_path},
                           {"frames", host_result.frames},
                           {"setpoints", host_result.new_setpoints},
                           {"faults", host_result.faults},
                           {"host_hash", host_result.hash},
                           {"qemu_hash", target.hash},
                           {"bit_identical", identical}};
  std::ofstream(out_dir + "/demo_report.json") << report.dump(2) << "\n";
  return identical ? 0 : 1;
}

}  // namespace gpsplace::cli
