// `gpsplace hil --blob FILE --task peg [--config FILE.yaml] --condition I --runtime host|qemu
//               [--seed S] [--noise] [--faults drop=P,corrupt=P,delay_ms=D,seed=S]
//               [--trace FILE.csv] [--json]`
// One hardware-in-the-loop episode: the simulated arm against the controller firmware on the
// host or on the Cortex-M4F under QEMU (host/hil/hil_episode.hpp). Exit codes: 0 the episode
// ran (whatever its placement error), 1 the runtime failed or refused (missing QEMU or image,
// blob identity mismatch, no reply), 2 bad usage or input.
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "config/yaml_section.hpp"
#include "hil/hil_episode.hpp"
#include "hil/runtime_process.hpp"
#include "sim/errors.hpp"
#include "train/evaluate.hpp"
#include "train/run_directory.hpp"
#include "train/train_config.hpp"

namespace gpsplace::cli {

int run_hil(int argc, char** argv) {
  CLI::App app{"Run one hardware-in-the-loop episode: simulated arm against the controller firmware"};
  std::string blob_path, task = "peg", config_path, runtime = "host", faults, trace_path;
  hil::HilOptions options;
  bool json = false;
  app.add_option("--blob", blob_path, "parameter blob (the runtime is given the same file)")->required();
  app.add_option("--task", task, "peg, book or hanger (default config of that task)");
  app.add_option("--config", config_path, "training config the blob was trained with (overrides --task)");
  app.add_option("--condition", options.condition, "condition index")->required()->check(CLI::NonNegativeNumber);
  app.add_option("--runtime", runtime, "host (gpsplace_fw_host) or qemu (gpsplace_hil.elf on mps2-an386)")
      ->check(CLI::IsMember({"host", "qemu"}));
  app.add_option("--seed", options.seed, "seed of the episode (plant and noise), as for gpsplace eval");
  app.add_flag("--noise", options.noise, "sample the controller's exploration noise");
  app.add_option("--faults", faults, "drop=P,corrupt=P,delay_ms=D,delay_p=P,nan_at=T,seed=S");
  app.add_option("--trace", trace_path, "write the applied setpoints per step (CSV, as gpsplace eval --trace)");
  app.add_option("--watchdog-ms", options.watchdog_ms, "controller watchdog between sensor frames (0: off)");
  app.add_option("--resend-ms", options.resend_ms, "resend a sensor frame after this long without a setpoint")
      ->check(CLI::Range(1u, 60000u));
  app.add_flag("--icount", options.icount, "qemu: -icount shift=0, report instructions per control tick");
  app.add_option("--runtime-blob", options.runtime_blob_path, "load this blob into the runtime instead of --blob");
  app.add_option("--fw-host", options.fw_host_path, "host runtime program (default: gpsplace_fw_host beside gpsplace)");
  app.add_option("--image", options.image_path, "Cortex-M4F image (default: the build's gpsplace_hil.elf)");
  app.add_option("--link-bench", options.link_bench_round_trips,
                 "after the episode, time this many sensor-frame/setpoint round trips")
      ->check(CLI::Range(0, 1000000));
  app.add_flag("--json", json, "print the report as JSON");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  options.blob_path = blob_path;
  options.runtime = runtime == "qemu" ? hil::RuntimeKind::kQemu : hil::RuntimeKind::kHost;
  hil::HilReport report;
  try {
    options.faults = hil::parse_fault_plan(faults);
    const host::TrainConfig config =
        config_path.empty() ? host::default_train_config(task) : host::load_train_config(config_path);
    report = hil::run_hil_episode(config.plant, config.task, options);
  } catch (const hil::RuntimeStartError& e) {
    std::fprintf(stderr, "gpsplace hil: %s\n", e.what());
    return 1;
  } catch (const hil::HilError& e) {
    std::fprintf(stderr, "gpsplace hil: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {  // config, model, blob and argument errors
    std::fprintf(stderr, "gpsplace hil: %s\n", e.what());
    return 2;
  }
  try {
    if (!trace_path.empty()) {
      host::write_text_file_atomic(trace_path, host::setpoint_trace_csv({report.setpoints}));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace hil: %s\n", e.what());
    return 1;
  }
  if (json) {
    std::printf("%s\n", hil::hil_report_json(report).c_str());
  } else {
    std::printf("hil %s condition %d: error %.3f cm %s, %d ticks, frames sent %llu (dropped %u, corrupted %u), "
                "rejected %u, timeouts %u, faults %u, limit violations %u, episode %.3f s\n",
                report.runtime.c_str(), report.condition, report.placement_error_cm,
                report.success ? "success" : "failure", report.ticks,
                static_cast<unsigned long long>(report.frames_sent), report.injected.dropped,
                report.injected.corrupted, report.status.counters.frames_rejected, report.status.counters.timeouts,
                report.status.counters.faults, report.setpoint_limit_violations, report.episode_seconds);
  }
  return 0;
}

}  // namespace gpsplace::cli
