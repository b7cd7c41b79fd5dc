// Golden-replay image: validates the blob the host placed at kBlobAddress, runs the replay input
// at kReplayAddress through the target loop (replay.hpp) and prints
//   blob=<status> replay=<status> frames=<n> setpoints=<n> faults=<n> hash=<16 hex digits>
// The exit code is kExitPass only when both succeeded.
#include "board.hpp"
#include "console.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/replay.hpp"
#include "semihosting.hpp"

namespace {

alignas(16) uint8_t g_arena[4096];

}  // namespace

extern "C" int firmware_main() {
  using namespace gpsplace;
  using namespace gpsplace::board;
  const uint8_t* blob_bytes = reinterpret_cast<const uint8_t*>(kBlobAddress);
  BlobView blob;
  BlobError error;
  const Status loaded = blob_load(blob_bytes, kBlobCapacity, &blob, &error);
  console_write("blob=");
  console_write(status_name(loaded));
  if (loaded != Status::kOk) {
    console_write(" offset=");
    console_write_u32(error.offset);
    console_write(" field=");
    console_write(error.field);
    console_write("\n");
    return kExitFail;
  }
  if (runtime_arena_bytes(blob) > sizeof g_arena) {
    console_write(" replay=kArenaTooSmall\n");
    return kExitFail;
  }
  Arena arena;
  arena_init(&arena, g_arena, sizeof g_arena);
  ReplayResult result;
  const Status replayed = replay_run(blob, loop_default_params(),
                                     reinterpret_cast<const uint8_t*>(kReplayAddress),
                                     kReplayCapacity, &arena, &result);
  console_write(" replay=");
  console_write(status_name(replayed));
  console_write(" frames=");
  console_write_u32(result.frames);
  console_write(" setpoints=");
  console_write_u32(result.new_setpoints);
  console_write(" faults=");
  console_write_u32(result.faults);
  console_write(" hash=");
  console_write_hex64(result.hash);
  console_write("\n");
  return replayed == Status::kOk ? kExitPass : kExitFail;
}
