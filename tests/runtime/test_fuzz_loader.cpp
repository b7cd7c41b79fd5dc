// Loader robustness: random mutations of a valid blob (CRC re-sealed so that they reach the
// section validators) never crash, and whatever loads can be executed.
#include <gtest/gtest.h>

#include <random>

#include "blob_writer.hpp"
#include "demo_vectors.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/blob_encoder.hpp"
#include "gpsplace/tvlg.hpp"

namespace gpsplace::host {
namespace {

TEST(LoaderFuzz, MutatedBlobsAreRejectedOrExecutable) {
  const std::vector<uint8_t> valid = write_blob(demo_blob_spec(2));
  std::mt19937 gen(12345);
  std::uniform_int_distribution<size_t> pos_in_front(0, 255);
  std::uniform_int_distribution<size_t> pos_any(0, valid.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255), kind(0, 3);
  int accepted = 0, rejected = 0;
  std::vector<uint8_t> work;
  alignas(16) uint8_t arena_memory[1024];
  for (int iteration = 0; iteration < 5000; ++iteration) {
    work = valid;
    const int mutations = 1 + iteration % 4;
    for (int m = 0; m < mutations; ++m) {
      // Header, table and section headers are where structure lives: mutate them more often.
      const size_t at = kind(gen) == 0 ? pos_any(gen) : pos_in_front(gen);
      work[at] = static_cast<uint8_t>(byte(gen));
    }
    size_t size = work.size();
    if (iteration % 7 == 0) size -= static_cast<size_t>(byte(gen)) % 64;
    blob_reseal(work.data(), size);
    BlobView view;
    BlobError error;
    const Status st = blob_load(work.data(), size, &view, &error);
    if (st != Status::kOk) {
      ++rejected;
      EXPECT_EQ(error.status, st);
      EXPECT_LT(error.offset, std::max<size_t>(size, 32));
      continue;
    }
    ++accepted;
    Arena arena;
    arena_init(&arena, arena_memory, sizeof arena_memory);
    TvlgWorkspace ws;
    ASSERT_EQ(tvlg_workspace_init(view, &arena, &ws), Status::kOk);
    std::vector<float> x(view.tvlg.state_dim, 0.1f), theta(view.safety.joints, 0.0f);
    std::vector<float> inc(view.safety.joints), sp(view.safety.joints);
    Rng rng;
    rng_seed(&rng, iteration);
    ASSERT_EQ(tvlg_step(view, &ws, view.tvlg.conditions - 1, view.tvlg.horizon - 1, x.data(),
                        theta.data(), &rng, inc.data(), sp.data()),
              Status::kOk);
    for (uint32_t i = 0; i < view.safety.joints; ++i) {
      EXPECT_GE(sp[i], view.safety.lower[i]);
      EXPECT_LE(sp[i], view.safety.upper[i]);
    }
  }
  EXPECT_GT(rejected, 1000);
  EXPECT_GT(accepted, 100);  // mutations of float payload bytes often stay valid
}

}  // namespace
}  // namespace gpsplace::host
