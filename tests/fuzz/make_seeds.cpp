// Seed corpora for the fuzz harnesses, generated from valid inputs written by the project's own
// writers: `make_seeds DIR` writes DIR/blob/*.blob (host blob writer: TVLG controllers of
// several sizes, with and without metadata, with float32 and int8 CNN sections),
// DIR/loop/*.bin (control-byte + sensor-frame records: a valid episode, re-arming, a stop)
// and, when the link codec is built, DIR/link/*.bin (frames of every type, streams with
// garbage, a corrupted CRC and a frame split across garbage).
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "blob_writer.hpp"
#include "demo_vectors.hpp"
#include "fuzz_inputs.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/state.hpp"
#ifdef GPSPLACE_FUZZ_LINK
#include "gpsplace/link.hpp"
#endif

namespace {

using namespace gpsplace;

void write_file(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error(path + ": cannot write");
}

int blob_seeds(const std::string& dir) {
  int count = 0;
  auto emit = [&](const std::string& name, const std::vector<uint8_t>& blob) {
    host::ValidatedBlob v;
    host::load_blob_bytes(blob, &v);
    std::printf("  blob/%-28s %6zu bytes  %s\n", name.c_str(), blob.size(), status_name(v.status));
    write_file(dir + "/" + name, blob);
    ++count;
  };
  emit("tiny_m1_t1_n1_p0.blob", host::write_blob(fuzzinput::small_spec(1, 1, 1, 0, 1)));
  emit("small_m2_t3_n2_p1.blob", host::write_blob(fuzzinput::small_spec(2, 3, 2, 1, 2)));
  emit("ur10_m1_t2.blob", host::write_blob(fuzzinput::small_spec(1, 2, 6, 3, 3)));
  emit("no_metadata_m3_t2_n3_p1.blob", host::write_blob(fuzzinput::small_spec(3, 2, 3, 1, 4, false)));
  emit("overflowing_gains_ur10.blob", host::write_blob(fuzzinput::overflowing_gains_spec()));
  emit("n8_p1_m1_t1.blob", host::write_blob(fuzzinput::small_spec(1, 1, 8, 1, 5)));
  // The demo controller shape (M = 4, T = 20, UR10 dims) cut to two steps to stay small.
  host::BlobSpec demo = host::demo_blob_spec(6);
  demo.tvlg.horizon = 2;
  host::BlobSpec cut = fuzzinput::small_spec(4, 2, 6, 3, 6);
  cut.safety = demo.safety;
  cut.layout = demo.layout;
  emit("demo_shape_m4_t2.blob", host::write_blob(cut));
  struct CnnCase {
    const char* name;
    uint32_t joints, side;
    bool pool2;
    uint32_t fc1, channels;
    bool int8;
    bool soft_argmax = false;
    uint32_t head_bits = 8;  // 16: the int8 section's 16-bit head
  };
  const CnnCase cases[] = {
      {"cnn_f32_fc1.blob", 2, 6, false, 4, 3, false},
      {"cnn_f32_nofc1_pool2.blob", 2, 8, true, 0, 1, false},
      {"cnn_s8_fc1.blob", 2, 6, false, 4, 3, true},
      {"cnn_s8_nofc1.blob", 1, 4, false, 0, 2, true},
      {"cnn_s8_pool2_fc1.blob", 3, 8, true, 3, 3, true},
      {"cnn_f32_soft_argmax_fc1.blob", 2, 6, false, 4, 3, false, true},
      {"cnn_s8_soft_argmax_nofc1.blob", 2, 8, true, 0, 3, true, true},
      {"cnn_s8_head16_fc1.blob", 2, 6, false, 4, 3, true, false, 16},
      {"cnn_s8_head16_soft_argmax_nofc1.blob", 2, 8, true, 0, 3, true, true, 16},
  };
  for (const CnnCase& c : cases) {
    const cnn::CnnArchitecture a =
        fuzzinput::small_cnn_architecture(c.joints, c.side, c.pool2, c.fc1, c.channels, c.soft_argmax);
    emit(c.name, fuzzinput::cnn_blob(c.joints, 1, a, c.int8, 40 + count, c.head_bits));
  }
  return count;
}

// Loop records: control byte (low two bits 3 = step, 0 = arm, 1 = stop, 2 = poll), then one
// SensorFrame. Frames are those of an arm at rest in the middle of its limits.
int loop_seeds(const std::string& dir) {
  auto frame_at = [](float phase) {
    SensorFrame f;
    std::memset(&f, 0, sizeof f);
    for (uint32_t i = 0; i < 6; ++i) {
      f.q[i] = 0.1f * static_cast<float>(i) + phase;
      f.qd[i] = 0.05f;
    }
    f.flange_rotation[0] = f.flange_rotation[4] = f.flange_rotation[8] = 1.0f;
    f.flange_position[0] = -0.7f;
    f.flange_position[2] = 0.4f;
    f.flange_velocity[1] = 0.01f;
    return f;
  };
  auto record = [](std::vector<uint8_t>* out, uint8_t control, const SensorFrame& f) {
    out->push_back(control);
    const uint8_t* p = reinterpret_cast<const uint8_t*>(&f);
    out->insert(out->end(), p, p + sizeof f);
  };
  std::vector<uint8_t> episode, rearm, stop;
  for (int t = 0; t < 8; ++t) record(&episode, 3, frame_at(0.01f * t));
  for (int t = 0; t < 3; ++t) record(&rearm, 3, frame_at(0.0f));
  record(&rearm, 0 | (1 << 2) | (1 << 3), frame_at(0.0f));  // arm condition 1 with noise
  for (int t = 0; t < 3; ++t) record(&rearm, 3, frame_at(0.02f));
  record(&stop, 3, frame_at(0.0f));
  record(&stop, 1, frame_at(0.0f));
  record(&stop, 2, frame_at(0.0f));
  record(&stop, 0, frame_at(0.0f));
  record(&stop, 3, frame_at(0.0f));
  write_file(dir + "/episode.bin", episode);
  write_file(dir + "/rearm_noise.bin", rearm);
  write_file(dir + "/stop_poll_arm.bin", stop);
  return 3;
}

#ifdef GPSPLACE_FUZZ_LINK
int link_seeds(const std::string& dir) {
  uint8_t buf[kLinkMaxFrame];
  std::vector<std::vector<uint8_t>> frames;
  auto add = [&](size_t n) {
    if (n == 0) throw std::runtime_error("link seed: writer refused");
    frames.emplace_back(buf, buf + n);
  };
  add(link_write_hello(LinkHello{1, 3}, 0, buf, sizeof buf));
  add(link_write_hello_reply(LinkHelloReply{1, 2, 0xdeadbeef, 4096, 0, 1, 6, 4, 20}, 1, buf, sizeof buf));
  add(link_write_arm(LinkArm{2, 12345, 500, 1}, 2, buf, sizeof buf));
  add(link_write_empty(LinkType::kDisarm, 3, buf, sizeof buf));
  add(link_write_empty(LinkType::kStatusRequest, 4, buf, sizeof buf));
  LinkSensorFrame s;
  std::memset(&s, 0, sizeof s);
  s.tick = 7;
  s.joints = 6;
  for (int i = 0; i < 6; ++i) s.frame.q[i] = 0.1f * i;
  s.frame.flange_rotation[0] = s.frame.flange_rotation[4] = s.frame.flange_rotation[8] = 1.0f;
  add(link_write_sensor_frame(s, 5, buf, sizeof buf));
  const uint8_t pixels[24] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24};
  LinkImageChunk c{9, 0, 2, 4, 2, 3, kLinkPixelU8, 0, 7, 24, pixels};
  add(link_write_image_chunk(c, 6, buf, sizeof buf));
  LinkSetpoint sp;
  std::memset(&sp, 0, sizeof sp);
  sp.tick = 7;
  sp.step = 1;
  sp.joints = 6;
  sp.flags = kLinkSetpointNew | kLinkSetpointValid;
  add(link_write_setpoint(sp, 7, buf, sizeof buf));
  LinkStatus st;
  std::memset(&st, 0, sizeof st);
  st.counters.frames_ok = 10;
  st.work_clock_hz = 25000000;
  add(link_write_status(st, 8, buf, sizeof buf));
  add(link_write_fault(LinkFault{static_cast<uint8_t>(Status::kSensorNonFinite), 4, 3, 1000}, 9, buf, sizeof buf));
  int count = 0;
  for (const auto& f : frames) write_file(dir + "/frame_" + std::to_string(count++) + ".bin", f);
  std::vector<uint8_t> stream = {0x00, 0xA5, 0x11, 0x5A};  // leading garbage
  for (const auto& f : frames) stream.insert(stream.end(), f.begin(), f.end());
  write_file(dir + "/stream_all.bin", stream);
  std::vector<uint8_t> bad_crc = frames[5];
  bad_crc.back() ^= 0x40;
  bad_crc.insert(bad_crc.end(), frames[2].begin(), frames[2].end());
  write_file(dir + "/bad_crc_then_arm.bin", bad_crc);
  std::vector<uint8_t> split(frames[5].begin(), frames[5].begin() + 11);
  split.insert(split.end(), {0xA5, 0x5A, 0x01});
  split.insert(split.end(), frames[0].begin(), frames[0].end());
  write_file(dir + "/truncated_then_hello.bin", split);
  return count + 3;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds DIR   (writes DIR/blob, DIR/loop, DIR/link)\n");
    return 2;
  }
  const std::string root = argv[1];
  try {
    int n = blob_seeds(root + "/blob");
    n += loop_seeds(root + "/loop");
#ifdef GPSPLACE_FUZZ_LINK
    n += link_seeds(root + "/link");
#endif
    std::printf("make_seeds: %d seed files under %s\n", n, root.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
