// cnn_prepare and cnn_infer allocate nothing: operator new and malloc are replaced in this test
// binary (under AddressSanitizer: its allocation hook is defined) and count calls while a flag
// is set.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include "cnn/cnn_export.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn_test_util.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// Under AddressSanitizer the allocator is the sanitizer's (replacing malloc here would hand its
// pointers to glibc's free): count through its allocation hook instead, a weak function the
// sanitizer calls on every malloc, calloc, realloc and operator new.
extern "C" void __sanitizer_malloc_hook(const volatile void*, size_t) { note(); }
#else
extern "C" void* __libc_malloc(size_t size);
extern "C" void* __libc_calloc(size_t n, size_t size);
extern "C" void* __libc_realloc(void* p, size_t size);
extern "C" void __libc_free(void* p);

extern "C" void* malloc(size_t size) {
  note();
  return __libc_malloc(size);
}
extern "C" void* calloc(size_t n, size_t size) {
  note();
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, size_t size) {
  note();
  return __libc_realloc(p, size);
}
extern "C" void free(void* p) { __libc_free(p); }

void* operator new(size_t size) {
  note();
  void* p = __libc_malloc(size ? size : 1);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }
#endif

namespace gpsplace::cnn::test {
namespace {

TEST(CnnNoAllocation, PrepareAndInferAllocateNothing) {
  const CnnArchitecture a = small_architecture(16, false, 26);
  const CnnFloatWeights w = random_weights(a, 1);
  const ObservationNormalisation norm = identity_normalisation(a);
  const std::vector<uint8_t> images = random_images(a, 2, 2);
  const std::vector<float> joints = random_joints(a, 2, 3);
  CnnInt8Model q;
  std::string error;
  ASSERT_TRUE(quantise_cnn(w, norm, images.data(), joints.data(), 2, &q, &error));
  CnnInt8Model q16;
  QuantisationOptions head16;
  head16.head_bits = 16;
  ASSERT_TRUE(quantise_cnn(w, norm, images.data(), joints.data(), 2, &q16, &error, head16)) << error;
  const AlignedPayload n(export_observation_normalisation_section(norm));
  for (const std::vector<uint8_t>& section :
       {export_cnn_section_float32(w), export_cnn_section_int8(q, &error), export_cnn_section_int8(q16, &error)}) {
    const AlignedPayload p(section);
    std::vector<uint8_t> arena(1 << 20);
    float action[6] = {};
    g_allocations = 0;
    g_counting = true;
    // The whole runtime path, from validation to inference.
    CnnModelView m;
    ObservationNormalisationView nv;
    CnnStatus s = validate_cnn_section(p.data(), p.size(), &m);
    if (s == CnnStatus::kOk) s = validate_observation_normalisation_section(n.data(), n.size(), &nv);
    if (s == CnnStatus::kOk) s = cnn_attach_normalisation(&m, nv);
    CnnWorkspace ws;
    if (s == CnnStatus::kOk) s = cnn_prepare(m, arena.data(), arena.size(), &ws);
    for (int k = 0; k < 3 && s == CnnStatus::kOk; ++k) {
      s = cnn_infer(m, ws, CnnImage{images.data(), 16, 16, 3}, joints.data(), action);
    }
    g_counting = false;
    EXPECT_EQ(s, CnnStatus::kOk);
    EXPECT_EQ(g_allocations.load(), 0);
    // The counter works: a vector allocation is seen.
    g_counting = true;
    std::vector<int>* probe = new std::vector<int>(10);
    g_counting = false;
    EXPECT_GE(g_allocations.load(), 1);
    delete probe;
    EXPECT_NE(action[0], 0.0f);
  }
}

}  // namespace
}  // namespace gpsplace::cnn::test
