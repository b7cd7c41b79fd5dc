#pragma once
// One hardware-in-the-loop episode: the simulated arm (sim::Plant) is the plant, the controller
// firmware — as a host process or on the Cortex-M4F under QEMU — is the controller, and the
// link (link.hpp) is all they share. Lockstep per control step t = 0..T-1:
//
//   observe the plant → sensor frame (fill_sensor_frame: the same float bits the evaluator
//   feeds the runtime) → send (through the fault injector) → wait for the setpoint of tick t
//   (resend the same frame after resend_ms without one) → step the plant one control period
//   with it (or hold the measured position when the controller has no safe setpoint yet).
//
// Before the episode the harness says hello and checks the controller's blob identity (the
// header CRC-32 field and total size) against its own blob, then arms condition, seed and
// noise; afterwards it reads the controller's counters. Seeds: the plant is reset and the
// controller armed with host::episode_seed(seed, 0, condition, 0), as `gpsplace eval --seed`
// does for its first run, so that both commands command the same setpoints.
#include <cstdint>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "gpsplace/link.hpp"
#include "hil/fault_plan.hpp"
#include "sim/scene_config.hpp"

namespace gpsplace::hil {

enum class RuntimeKind { kHost, kQemu };

struct HilOptions {
  RuntimeKind runtime = RuntimeKind::kHost;
  std::string blob_path;          // the harness's blob: identity, safety limits, dimensions
  std::string runtime_blob_path;  // the blob loaded into the controller ("" = blob_path)
  int condition = 0;
  uint64_t seed = 1;
  bool noise = false;
  FaultPlan faults;
  // Controller: most ms between sensor frames while running. In lockstep that gap is host time
  // (plant step, link, scheduling on a shared machine), hence generous.
  uint32_t watchdog_ms = 500;
  uint32_t resend_ms = 100;    // harness: resend a sensor frame after this long without a reply
  int max_attempts = 50;       // transmissions of one sensor frame before giving up
  bool icount = false;         // qemu: -icount shift=0 (1 instruction per virtual ns)
  std::string fw_host_path;    // "" = default_fw_host_path()
  std::string qemu_path;       // "" = qemu-system-arm from PATH
  std::string image_path;      // "" = default_hil_image_path(icount)
  double start_timeout_s = 20.0;  // runtime start and hello
  // After the episode: this many further sensor-frame → setpoint round trips, one at a time,
  // to measure the link (the loop is done or disarmed then, so the controller answers with its
  // held setpoint: decode, loop refusal and encode, no controller arithmetic).
  int link_bench_round_trips = 0;
};

struct HilReport {
  std::string runtime;  // "host" or "qemu"
  bool icount = false;  // qemu ran with -icount shift=0: work clock counts are instructions × 40
  int condition = 0;
  double placement_error_cm = 0.0;
  bool success = false;
  int ticks = 0;  // control steps the plant ran
  uint64_t frames_sent = 0;  // every frame the harness submitted (all types), dropped ones included
  uint64_t frames_received = 0;
  InjectedCounts injected;
  uint32_t resends = 0;
  uint32_t setpoint_limit_violations = 0;
  uint32_t faults_reported = 0;  // fault messages received
  LinkStatus status{};           // the controller's counters after the episode
  uint32_t blob_crc = 0, blob_size = 0;
  Eigen::MatrixXd setpoints;     // T×n, the setpoints applied to the plant (rad)
  Eigen::MatrixXi setpoint_flags;  // T×1: flags of the applied setpoint
  double start_seconds = 0.0;    // runtime start to hello reply
  double episode_seconds = 0.0;  // arm to the last setpoint
  uint64_t episode_frames = 0;   // frames both ways in that time
  double total_seconds = 0.0;
  int link_bench_round_trips = 0;
  double link_bench_seconds = 0.0;
  uint64_t link_bench_bytes = 0;  // both directions
};

// The controller refused or failed the protocol (identity mismatch, invalid blob, no reply).
class HilError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs one episode. Throws HilError, RuntimeStartError (runtime_process.hpp), or
// std::runtime_error for a blob that does not fit the plant.
HilReport run_hil_episode(const sim::PlantConfig& plant_config, const sim::TaskConfig& task_config,
                          const HilOptions& options);

// {"placement_error_cm":..,"success":..,"ticks":..,"frames_sent":..,"frames_dropped_injected":..,
//  "frames_corrupted_injected":..,"frames_rejected":..,"timeouts":..,"faults":..,
//  "setpoint_limit_violations":..} followed by details (runtime, counters, timings).
std::string hil_report_json(const HilReport& report);

}  // namespace gpsplace::hil
