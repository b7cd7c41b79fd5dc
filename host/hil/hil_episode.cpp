// The HIL episode (hil_episode.hpp).
#include "hil/hil_episode.hpp"

#include <cfloat>
#include <cmath>
#include <map>
#include <memory>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "blob/blob_writer.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/loop.hpp"
#include "hil/link_peer.hpp"
#include "hil/runtime_process.hpp"
#include "sim/plant.hpp"
#include "train/rollout.hpp"

namespace gpsplace::hil {
namespace {

constexpr uint16_t kHarnessSoftwareVersion = 1;

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::vector<uint8_t> frame_buffer() { return std::vector<uint8_t>(kLinkMaxFrame); }

// Encodes with one of the typed writers into a fresh buffer trimmed to the frame.
template <typename Write>
std::vector<uint8_t> encode(Write write) {
  std::vector<uint8_t> buf = frame_buffer();
  const size_t size = write(buf.data(), buf.size());
  if (size == 0) throw HilError("internal: a link message did not encode");
  buf.resize(size);
  return buf;
}

// The blob's safety limits as the controller applies them (float), for the harness's check.
struct Limits {
  std::vector<float> lower, upper, max_increment;
};

Limits limits_of(const BlobView& blob) {
  Limits l;
  for (uint32_t i = 0; i < blob.safety.joints; ++i) {
    l.lower.push_back(blob.safety.lower[i]);
    l.upper.push_back(blob.safety.upper[i]);
    l.max_increment.push_back(blob.safety.max_increment[i]);
  }
  return l;
}

// A setpoint is outside the limits when any joint is non-finite or outside [lower, upper], or,
// for a new setpoint, moves more than max_increment from the measured angle of the frame it
// answers. The increment bound allows the rounding of one float add and subtract
// (setpoint = theta + u, then setpoint - theta): 2 ulp of |theta| + m.
bool violates(const Limits& l, const LinkSetpoint& sp, const float* theta) {
  for (size_t i = 0; i < l.lower.size(); ++i) {
    const float s = sp.q_cmd[i];
    if (!std::isfinite(s) || s < l.lower[i] || s > l.upper[i]) return true;
    if ((sp.flags & kLinkSetpointNew) != 0 && theta != nullptr) {
      const float m = l.max_increment[i];
      const float tolerance = 2.0f * FLT_EPSILON * (std::fabs(theta[i]) + m);
      if (std::fabs(s - theta[i]) > m + tolerance) return true;
    }
  }
  return false;
}

void check_blob_fits_plant(const BlobView& blob, sim::Plant& plant, int condition) {
  const int n = plant.dofs();
  if (blob.tvlg.conditions == 0) throw std::runtime_error("the blob has no TVLG controller section");
  if (static_cast<int>(blob.tvlg.action_dim) != n || static_cast<int>(blob.safety.joints) != n) {
    throw std::runtime_error("the blob's controllers drive " + std::to_string(blob.tvlg.action_dim) +
                             " joints but the arm has " + std::to_string(n));
  }
  if (static_cast<int>(blob.tvlg.horizon) < plant.horizon()) {
    throw std::runtime_error("the blob's controllers have T=" + std::to_string(blob.tvlg.horizon) +
                             " steps, the task needs " + std::to_string(plant.horizon()));
  }
  if (condition < 0 || condition >= plant.num_conditions() ||
      condition >= static_cast<int>(blob.tvlg.conditions)) {
    throw std::runtime_error("condition " + std::to_string(condition) + " is out of range [0, " +
                             std::to_string(std::min<int>(plant.num_conditions(), blob.tvlg.conditions) - 1) + "]");
  }
}

std::string hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

class Session {
 public:
  Session(RuntimeProcess* process, HilReport* report) : process_(process), peer_(process->read_fd(), process->write_fd()), report_(report) {}

  LinkPeer& peer() { return peer_; }

  [[noreturn]] void fail(const std::string& what) {
    std::string text = what;
    if (!process_->running()) text += " (the runtime exited)";
    text += "; " + process_->description() + " said: " + process_->diagnostics();
    throw HilError(text);
  }

  void send(const std::vector<uint8_t>& frame) {
    if (!peer_.send(frame)) fail("the link to the runtime closed while sending");
  }

  // The next frame of `type` before `deadline`. Faults and stale frames are noted on the way.
  bool await(LinkType type, Clock::time_point deadline, ReceivedFrame* out) {
    while (peer_.receive(deadline, out)) {
      if (out->type == static_cast<uint8_t>(type)) return true;
      note_other(*out);
    }
    if (peer_.closed()) fail("the link to the runtime closed");
    return false;
  }

  void note_other(const ReceivedFrame& f) {
    if (f.type == static_cast<uint8_t>(LinkType::kFault)) {
      LinkFault fault;
      if (link_read_fault(f.view(), &fault) == LinkError::kNone) {
        report_->faults_reported += 1;
        last_fault_ = fault;
      }
    }
  }

 private:
  RuntimeProcess* process_;
  LinkPeer peer_;
  HilReport* report_;
  LinkFault last_fault_{};
};

}  // namespace

HilReport run_hil_episode(const sim::PlantConfig& plant_config, const sim::TaskConfig& task_config,
                          const HilOptions& options) {
  const Clock::time_point t_begin = Clock::now();
  HilReport report;
  report.runtime = options.runtime == RuntimeKind::kHost ? "host" : "qemu";
  report.condition = options.condition;
  report.icount = options.runtime == RuntimeKind::kQemu && options.icount;

  host::ValidatedBlob blob;
  std::string message;
  if (!host::read_blob_file(options.blob_path, &blob, &message)) throw std::runtime_error(message);
  if (blob.status != Status::kOk) {
    throw std::runtime_error(options.blob_path + ": invalid blob: " + host::describe_blob_error(blob.error));
  }
  report.blob_crc = read_u32_le(blob.bytes.data() + header_offset::kCrc);
  report.blob_size = read_u32_le(blob.bytes.data() + header_offset::kTotalSize);
  const Limits limits = limits_of(blob.view);

  sim::Plant plant(plant_config, task_config);
  check_blob_fits_plant(blob.view, plant, options.condition);
  const int T = plant.horizon();
  const int n = plant.dofs();

  const std::string runtime_blob = options.runtime_blob_path.empty() ? options.blob_path : options.runtime_blob_path;
  std::unique_ptr<RuntimeProcess> process;
  if (options.runtime == RuntimeKind::kHost) {
    process = RuntimeProcess::start_host(options.fw_host_path.empty() ? default_fw_host_path() : options.fw_host_path,
                                         runtime_blob);
  } else {
    process = RuntimeProcess::start_qemu(options.qemu_path,
                                         options.image_path.empty() ? default_hil_image_path(options.icount) : options.image_path,
                                         runtime_blob, options.icount, options.start_timeout_s);
  }
  Session session(process.get(), &report);
  LinkPeer& peer = session.peer();
  const auto resend = std::chrono::milliseconds(options.resend_ms);

  // Hello until the controller answers (QEMU may still be booting), then check the identity.
  ReceivedFrame frame;
  LinkHelloReply hello{};
  {
    const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                          std::chrono::duration<double>(options.start_timeout_s));
    bool answered = false;
    while (!answered) {
      if (Clock::now() > deadline) session.fail("no hello reply within " + std::to_string(options.start_timeout_s) + " s");
      const LinkHello h{kLinkProtocolVersion, kHarnessSoftwareVersion};
      const uint16_t seq = peer.next_sequence();
      session.send(encode([&](uint8_t* p, size_t c) { return link_write_hello(h, seq, p, c); }));
      answered = session.await(LinkType::kHelloReply, std::min(deadline, Clock::now() + resend), &frame);
    }
    if (link_read_hello_reply(frame.view(), &hello) != LinkError::kNone) session.fail("malformed hello reply");
  }
  report.start_seconds = seconds_between(t_begin, Clock::now());
  if (hello.protocol_version != kLinkProtocolVersion) {
    session.fail("the runtime speaks link protocol " + std::to_string(hello.protocol_version) + ", the harness " +
                 std::to_string(kLinkProtocolVersion));
  }
  if (hello.blob_crc != report.blob_crc || hello.blob_size != report.blob_size) {
    throw HilError("blob identity mismatch: the runtime holds a blob with crc32 " + hex32(hello.blob_crc) + " and " +
                   std::to_string(hello.blob_size) + " bytes, but " + options.blob_path + " has crc32 " +
                   hex32(report.blob_crc) + " and " + std::to_string(report.blob_size) +
                   " bytes: refusing to run a controller other than the one given");
  }
  if (hello.blob_status != static_cast<uint8_t>(Status::kOk)) {
    throw HilError(std::string("the runtime rejected its blob: ") + status_name(static_cast<Status>(hello.blob_status)));
  }

  // Arm.
  const uint64_t episode_seed = host::episode_seed(options.seed, 0, options.condition, 0);
  {
    const LinkArm arm{static_cast<uint32_t>(options.condition), episode_seed, options.watchdog_ms,
                      static_cast<uint8_t>(options.noise ? 1 : 0)};
    const uint16_t seq = peer.next_sequence();
    session.send(encode([&](uint8_t* p, size_t c) { return link_write_arm(arm, seq, p, c); }));
    LinkStatus st{};
    if (!session.await(LinkType::kStatus, Clock::now() + std::chrono::seconds(5), &frame) ||
        link_read_status(frame.view(), &st) != LinkError::kNone) {
      session.fail("no status reply to arm");
    }
    if (st.last_status != static_cast<uint8_t>(Status::kOk)) {
      throw HilError(std::string("the runtime refused to arm: ") + status_name(static_cast<Status>(st.last_status)));
    }
  }

  // Lockstep episode.
  const Clock::time_point t_episode = Clock::now();
  const uint64_t frames_before_episode = peer.frames_sent() + peer.frames_received();
  plant.reset(options.condition, episode_seed);
  FaultInjector injector(options.faults);
  report.setpoints.setZero(T, n);
  report.setpoint_flags.setZero(T, 1);
  std::map<uint32_t, std::vector<float>> sent_q;  // tick → measured angles it carried
  bool finite = true;
  Eigen::VectorXd q_cmd(n);
  for (int t = 0; t < T; ++t) {
    const sim::Observation obs = plant.observe();
    LinkSensorFrame sensor{};
    sensor.tick = static_cast<uint32_t>(t);
    sensor.joints = static_cast<uint8_t>(n);
    host::fill_sensor_frame(obs, &sensor.frame);
    if (t == options.faults.nan_at_step) sensor.frame.q[0] = std::nanf("");
    sent_q[sensor.tick] = std::vector<float>(sensor.frame.q, sensor.frame.q + n);

    LinkSetpoint reply{};
    bool answered = false;
    for (int attempt = 0; !answered; ++attempt) {
      if (attempt >= options.max_attempts) {
        session.fail("no setpoint for control step " + std::to_string(t) + " after " +
                     std::to_string(options.max_attempts) + " transmissions");
      }
      if (attempt > 0) report.resends += 1;
      const uint16_t seq = peer.next_sequence();
      std::vector<uint8_t> bytes = encode([&](uint8_t* p, size_t c) { return link_write_sensor_frame(sensor, seq, p, c); });
      uint32_t delay_ms = 0;
      if (injector.apply(&bytes, &delay_ms) == FaultAction::kSend) {
        if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
        session.send(bytes);
      }
      const Clock::time_point deadline = Clock::now() + resend;
      while (!answered && session.await(LinkType::kSetpoint, deadline, &frame)) {
        LinkSetpoint sp{};
        if (link_read_setpoint(frame.view(), &sp) != LinkError::kNone) session.fail("malformed setpoint");
        const auto known = sent_q.find(sp.tick);
        if (violates(limits, sp, known != sent_q.end() ? known->second.data() : nullptr)) {
          report.setpoint_limit_violations += 1;
        }
        if (sp.tick == sensor.tick) {
          reply = sp;
          answered = true;
        }
      }
    }
    for (int j = 0; j < n; ++j) {
      // No safe setpoint yet (a fault before the first step): hold the measured position.
      const double cmd = (reply.flags & kLinkSetpointValid) != 0 ? static_cast<double>(reply.q_cmd[j]) : obs.q[j];
      q_cmd[j] = cmd;
      report.setpoints(t, j) = cmd;
      if (!std::isfinite(cmd)) finite = false;
    }
    report.setpoint_flags(t, 0) = reply.flags;
    plant.step(q_cmd);
    report.ticks = t + 1;
  }
  report.episode_seconds = seconds_between(t_episode, Clock::now());
  report.episode_frames = peer.frames_sent() + peer.frames_received() - frames_before_episode;

  // The controller's counters.
  {
    const uint16_t seq = peer.next_sequence();
    session.send(encode([&](uint8_t* p, size_t c) { return link_write_empty(LinkType::kStatusRequest, seq, p, c); }));
    if (!session.await(LinkType::kStatus, Clock::now() + std::chrono::seconds(5), &frame) ||
        link_read_status(frame.view(), &report.status) != LinkError::kNone) {
      session.fail("no status reply at the end of the episode");
    }
  }
  report.injected = injector.counts();
  report.frames_sent = peer.frames_sent() + report.injected.dropped;  // every frame, all types
  report.frames_received = peer.frames_received();
  if (report.status.loop_state == static_cast<uint8_t>(LoopState::kRunning)) {
    // The blob's horizon is longer than the task's: end the controller's episode here.
    const uint16_t seq = peer.next_sequence();
    session.send(encode([&](uint8_t* p, size_t c) { return link_write_empty(LinkType::kDisarm, seq, p, c); }));
    if (!session.await(LinkType::kStatus, Clock::now() + std::chrono::seconds(5), &frame)) {
      session.fail("no status reply to disarm");
    }
  }
  if (options.link_bench_round_trips > 0) {
    // Link round trips, one frame in flight: the rate a lockstep host can reach on this link.
    LinkSensorFrame sensor{};
    sensor.joints = static_cast<uint8_t>(n);
    host::fill_sensor_frame(plant.observe(), &sensor.frame);
    const Clock::time_point t0 = Clock::now();
    for (int i = 0; i < options.link_bench_round_trips; ++i) {
      sensor.tick = 1000000u + static_cast<uint32_t>(i);  // fresh ticks: not answered as duplicates
      const uint16_t seq = peer.next_sequence();
      const std::vector<uint8_t> bytes =
          encode([&](uint8_t* p, size_t c) { return link_write_sensor_frame(sensor, seq, p, c); });
      session.send(bytes);
      LinkSetpoint sp{};
      do {
        if (!session.await(LinkType::kSetpoint, Clock::now() + std::chrono::seconds(5), &frame) ||
            link_read_setpoint(frame.view(), &sp) != LinkError::kNone) {
          session.fail("no setpoint during the link measurement");
        }
      } while (sp.tick != sensor.tick);
      report.link_bench_bytes += bytes.size() + kLinkOverhead + frame.payload.size();
    }
    report.link_bench_seconds = seconds_between(t0, Clock::now());
    report.link_bench_round_trips = options.link_bench_round_trips;
  }
  const sim::Metrics metrics = plant.metrics();
  report.placement_error_cm = 100.0 * metrics.placement_error_m;
  report.success = metrics.success && finite;
  process->stop();
  report.total_seconds = seconds_between(t_begin, Clock::now());
  return report;
}

std::string hil_report_json(const HilReport& r) {
  nlohmann::ordered_json j;
  j["placement_error_cm"] = r.placement_error_cm;
  j["success"] = r.success;
  j["ticks"] = r.ticks;
  j["frames_sent"] = r.frames_sent;
  j["frames_dropped_injected"] = r.injected.dropped;
  j["frames_corrupted_injected"] = r.injected.corrupted;
  j["frames_rejected"] = r.status.counters.frames_rejected;
  j["timeouts"] = r.status.counters.timeouts;
  j["faults"] = r.status.counters.faults;
  j["setpoint_limit_violations"] = r.setpoint_limit_violations;
  j["runtime"] = r.runtime;
  j["condition"] = r.condition;
  j["frames_delayed_injected"] = r.injected.delayed;
  j["resends"] = r.resends;
  j["frames_received"] = r.frames_received;
  const LinkCounters& c = r.status.counters;
  j["controller"] = {
      {"loop_state", loop_state_name(static_cast<LoopState>(r.status.loop_state))},
      {"fault_reason", status_name(static_cast<Status>(r.status.fault_reason))},
      {"frames_ok", c.frames_ok},
      {"rejected_crc", c.rejected_crc},
      {"rejected_sync", c.rejected_sync},
      {"rejected_length", c.rejected_length},
      {"rejected_type", c.rejected_type},
      {"duplicates", c.duplicates},
      {"setpoints_sent", c.setpoints_sent},
      {"control_ticks", c.control_ticks},
  };
  char crc[16];
  std::snprintf(crc, sizeof crc, "%08x", r.blob_crc);
  j["blob"] = {{"crc32", crc}, {"size", r.blob_size}};
  nlohmann::ordered_json timing;
  timing["start_s"] = r.start_seconds;
  timing["episode_s"] = r.episode_seconds;
  timing["total_s"] = r.total_seconds;
  // Frames both ways during the lockstep episode (plant steps included) per second.
  timing["frames_per_s"] = r.episode_seconds > 0 ? static_cast<double>(r.episode_frames) / r.episode_seconds : 0.0;
  if (c.control_ticks > 0 && r.status.work_clock_hz > 0) {
    const double per_tick = static_cast<double>(r.status.work_total_counts) / c.control_ticks;
    timing["work_per_tick_us"] = per_tick * 1e6 / r.status.work_clock_hz;
    timing["work_max_tick_us"] = static_cast<double>(r.status.work_max_counts) * 1e6 / r.status.work_clock_hz;
    // Under -icount shift=0 one virtual nanosecond is one instruction.
    if (r.icount) timing["instructions_per_tick"] = per_tick * 1e9 / r.status.work_clock_hz;
  }
  if (r.link_bench_round_trips > 0 && r.link_bench_seconds > 0) {
    timing["link_round_trips_per_s"] = r.link_bench_round_trips / r.link_bench_seconds;
    timing["link_frames_per_s"] = 2.0 * r.link_bench_round_trips / r.link_bench_seconds;
    timing["link_bytes_per_s"] = static_cast<double>(r.link_bench_bytes) / r.link_bench_seconds;
  }
  j["timing"] = timing;
  return j.dump();
}

}  // namespace gpsplace::hil
