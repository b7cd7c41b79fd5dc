// Crafted bad CNN sections in parameter blobs: structure (format, dimensions, reserved words,
// padding, length), float values (NaN/Inf weights, normalisation std <= 0), int8 quantisation
// (scales <= 0, zero points, multipliers and shifts out of range, weight -128), and CNN sections
// inconsistent with the rest of the blob. Each rejected with its own status and CnnStatus name,
// loaded from an exact-size buffer.
#include "bad_blob_util.hpp"
#include "gpsplace/cnn.hpp"
#include "gpsplace/cnn_status.hpp"
#include "gpsplace/cnn_step.hpp"
#include "gpsplace/rng.hpp"

namespace gpsplace {
namespace {

using namespace badinput;

TEST(BadBlobs, MetadataReadAsCnnSection) {
  expect_rejected("metadata.type+1", with_u32(base_blob(), entry(3, 0), 5), {Status::kCnnSectionInvalid, kMeta, "k"});
}

// ---- CNN sections ---------------------------------------------------------------------------

struct CnnBlob {
  std::vector<Section> sections;  // tvlg, safety, layout, metadata, cnn, normalisation
  uint32_t cnn_offset = 0, norm_offset = 0;
  Bytes bytes() const { return fuzzinput::assemble_blob(sections); }
};

CnnBlob cnn_base(bool int8) {
  const cnn::CnnArchitecture a = fuzzinput::small_cnn_architecture(2, 6, false, 4, 3);
  CnnBlob c;
  c.sections = fuzzinput::split_sections(fuzzinput::cnn_blob(2, 1, a, int8, 21));
  const Bytes b = c.bytes();
  c.cnn_offset = read_u32_le(b.data() + entry(4, 4));
  c.norm_offset = read_u32_le(b.data() + entry(5, 4));
  return c;
}

Bytes cnn_with(CnnBlob c, uint32_t section, uint32_t at, uint32_t value) {
  write_u32_le(c.sections[section].second.data() + at, value);
  return c.bytes();
}
uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

TEST(BadBlobs, CnnBaseBlobsLoad) {
  for (bool int8 : {false, true}) {
    const Bytes b = cnn_base(int8).bytes();
    BlobError error{};
    BlobView view;
    ASSERT_EQ(load(b, b.size(), &error, &view), Status::kOk) << error.field;
    EXPECT_TRUE(view.has_cnn);
  }
}

TEST(BadBlobs, CnnSectionStructure) {
  for (bool int8 : {false, true}) {
    const CnnBlob c = cnn_base(int8);
    const int at = static_cast<int>(c.cnn_offset);
    const std::string f = int8 ? "int8 " : "float ";
    auto cnn = [&](uint32_t word, uint32_t v) { return cnn_with(c, 4, word, v); };
    struct W {
      const char* name;
      uint32_t word, value;
      const char* field;
    };
    const W words[] = {
        {"format 0", 0, 0, "kUnknownNumericFormat"},
        {"format 4", 0, 4, "kUnknownNumericFormat"},
        {"height 0", 4, 0, "kDimensionZero"},
        {"height 1025", 4, kCnnMaxImageSide + 1, "kDimensionTooLarge"},
        {"width 2^32-1", 8, 0xffffffffu, "kDimensionTooLarge"},
        {"channels 0", 12, 0, "kDimensionZero"},
        {"channels 5", 12, kCnnMaxImageChannels + 1, "kDimensionTooLarge"},
        {"conv1 channels 65", 16, kCnnMaxConvChannels + 1, "kDimensionTooLarge"},
        {"conv2 channels 0", 20, 0, "kDimensionZero"},
        {"pool flag 2", 24, 2, "kBadPoolFlag"},
        {"fc1 1025", 28, kCnnMaxFcOutputs + 1, "kDimensionTooLarge"},
        {"joint_dim 0", 32, 0, "kDimensionZero"},
        {"fc2 0", 36, 0, "kDimensionZero"},
        {"action_dim 17", 40, kCnnMaxActionDim + 1, "kDimensionTooLarge"},
        {"image_features 2", 44, 2, "kUnknownImageFeatures"},
        {"image_features soft-argmax on a flatten payload", 44, 1, "kSectionLengthMismatch"},
        {"height 1 (image too small)", 4, 1, "kImageTooSmall"},
        {"height 8 (length no longer matches)", 4, 8, "kSectionLengthMismatch"},
    };
    for (const W& w : words) expect_rejected(f + w.name, cnn(w.word, w.value), {Status::kCnnSectionInvalid, at, w.field});
    // Format 3 (int8 with a 16-bit head) on these payloads: a float one has the wrong length, an
    // 8-bit one an asymmetric concat.
    expect_rejected(f + "format 3", cnn(0, kCnnFormatInt8Head16),
                    {Status::kCnnSectionInvalid, at, int8 ? "kHeadZeroPointNotZero" : "kSectionLengthMismatch"});
    CnnBlob shorter = c;
    shorter.sections[4].second.resize(shorter.sections[4].second.size() - 16);
    expect_rejected(f + "16 bytes short", shorter.bytes(), {Status::kCnnSectionInvalid, at, "kSectionLengthMismatch"});
    CnnBlob tiny = c;
    tiny.sections[4].second.resize(40);
    expect_rejected(f + "shorter than its header", tiny.bytes(), {Status::kCnnSectionInvalid, at, "kTruncated"});
    // Alignment padding: after conv1's 108 weight bytes (int8, at 96) or after conv2's bias
    // (float: 3 floats at 48 + 432 + 16 + 432 = 928).
    const uint32_t pad = int8 ? 48 + 48 + 108 : 928 + 12;
    expect_rejected(f + "padding not zero", cnn(pad, 0x01010101u), {Status::kCnnSectionInvalid, at, "kPaddingNotZero"});
    // Inconsistent with the other sections.
    std::vector<Section> no_norm = c.sections;
    no_norm.pop_back();
    expect_rejected(f + "without normalisation", fuzzinput::assemble_blob(no_norm), {Status::kMissingSection, kAny, "observation_normalisation"});
    std::vector<Section> no_cnn = c.sections;
    no_cnn.erase(no_cnn.begin() + 4);
    expect_rejected(f + "normalisation without policy", fuzzinput::assemble_blob(no_cnn), {Status::kMissingSection, kAny, "cnn_policy"});
    const cnn::CnnArchitecture a3 = fuzzinput::small_cnn_architecture(3, 6, false, 4, 3);
    auto p3 = fuzzinput::cnn_payloads(a3, int8, 5);
    std::vector<Section> wrong_dims = c.sections;
    wrong_dims[4].second = p3.first;
    wrong_dims[5].second = p3.second;
    expect_rejected(f + "action_dim 3 vs n 2", fuzzinput::assemble_blob(wrong_dims), {Status::kActionDimMismatch, kAny, "cnn.action_dim"});
    cnn::CnnArchitecture a_joint = fuzzinput::small_cnn_architecture(2, 6, false, 4, 3);
    a_joint.joint_dim = 6;
    auto pj = fuzzinput::cnn_payloads(a_joint, int8, 6);
    wrong_dims = c.sections;
    wrong_dims[4].second = pj.first;
    wrong_dims[5].second = pj.second;
    expect_rejected(f + "joint_dim 6 vs 2n 4 and dX 10", fuzzinput::assemble_blob(wrong_dims), {Status::kJointCountMismatch, kAny, "cnn.joint_dim"});
    // A network that reads all of x (J = dX = 2n + 6P = 10) is a valid blob.
    cnn::CnnArchitecture a_state = a_joint;
    a_state.joint_dim = 10;
    auto ps = fuzzinput::cnn_payloads(a_state, int8, 7);
    std::vector<Section> state_dims = c.sections;
    state_dims[4].second = ps.first;
    state_dims[5].second = ps.second;
    const Bytes state_blob = fuzzinput::assemble_blob(state_dims);
    BlobError state_error{};
    BlobView state_view;
    EXPECT_EQ(load(state_blob, state_blob.size(), &state_error, &state_view), Status::kOk) << f << state_error.field;
    EXPECT_EQ(state_view.cnn.dims.joint_dim, state_view.layout.state_dim) << f;
    wrong_dims = c.sections;
    wrong_dims[5].second = pj.second;
    expect_rejected(f + "normalisation joint_dim 6 vs cnn 4", fuzzinput::assemble_blob(wrong_dims), {Status::kCnnSectionInvalid, kAny, "kNormalisationMismatch"});
  }
}

TEST(BadBlobs, CnnFloatValues) {
  const CnnBlob c = cnn_base(false);
  const int at = static_cast<int>(c.cnn_offset);
  // conv1 weights start at 48; the fc3 bias is the last array (A = 2 floats, padded to 16).
  const uint32_t last_bias = static_cast<uint32_t>(c.sections[4].second.size()) - 16;
  for (uint32_t word : {48u, 48u + 4 * 50, last_bias, last_bias + 4}) {
    for (float v : {kNaN, kInf, -kInf}) {
      expect_rejected("float weight " + std::to_string(word) + " non-finite", cnn_with(c, 4, word, bits(v)),
                      {Status::kCnnSectionInvalid, at, "kNonFiniteValue"});
    }
  }
  // Normalisation: joint_mean[0] at 16, joint_std at 32 (J = 4 floats), image_mean at 48, image_std at 64.
  const int nat = static_cast<int>(c.norm_offset);
  expect_rejected("joint_mean NaN", cnn_with(c, 5, 16, bits(kNaN)), {Status::kCnnSectionInvalid, nat, "kNonFiniteValue"});
  expect_rejected("joint_std 0", cnn_with(c, 5, 32, bits(0.0f)), {Status::kCnnSectionInvalid, nat, "kNonPositiveStd"});
  expect_rejected("joint_std -1", cnn_with(c, 5, 36, bits(-1.0f)), {Status::kCnnSectionInvalid, nat, "kNonPositiveStd"});
  expect_rejected("image_mean Inf", cnn_with(c, 5, 48, bits(kInf)), {Status::kCnnSectionInvalid, nat, "kNonFiniteValue"});
  expect_rejected("image_std 0", cnn_with(c, 5, 64, bits(0.0f)), {Status::kCnnSectionInvalid, nat, "kNonPositiveStd"});
  expect_rejected("image_std NaN", cnn_with(c, 5, 68, bits(kNaN)), {Status::kCnnSectionInvalid, nat, "k"});
  expect_rejected("normalisation reserved", cnn_with(c, 5, 12, 1), {Status::kCnnSectionInvalid, nat, "kReservedNotZero"});
  expect_rejected("normalisation phase_input 2", cnn_with(c, 5, 8, 2), {Status::kCnnSectionInvalid, nat, "kBadPhaseInput"});
  // The phase input takes the last of the J = 2n = 4 inputs: 3 from x fit neither 2n nor dX.
  expect_rejected("phase_input with J = 2n", cnn_with(c, 5, 8, 1), {Status::kJointCountMismatch, kAny, "cnn.joint_dim"});
  expect_rejected("normalisation channels 4 vs 3", cnn_with(c, 5, 4, 4), {Status::kCnnSectionInvalid, nat, "k"});
}

// A CNN blob loaded from 4-byte aligned storage it keeps alive, its workspace prepared in its
// own arena, and an image of the network's size with pixel i = (pixel_step * i) mod 256.
struct PreparedCnnBlob {
  std::vector<uint32_t> storage;
  BlobView view{};
  std::vector<uint8_t> arena;
  CnnWorkspace workspace{};
  std::vector<uint8_t> pixels;
  CnnImage image() const {
    const CnnDims& d = view.cnn.dims;
    return CnnImage{pixels.data(), d.image_height, d.image_width, d.image_channels};
  }
};

void prepare_cnn_blob(const Bytes& b, unsigned pixel_step, PreparedCnnBlob* p) {
  p->storage.assign((b.size() + 3) / 4, 0u);
  std::memcpy(p->storage.data(), b.data(), b.size());
  BlobError error{};
  ASSERT_EQ(blob_load(reinterpret_cast<const uint8_t*>(p->storage.data()), b.size(), &p->view, &error), Status::kOk)
      << error.field;
  p->arena.resize(cnn_arena_bytes(p->view.cnn));
  ASSERT_EQ(cnn_prepare(p->view.cnn, p->arena.data(), p->arena.size(), &p->workspace), CnnStatus::kOk);
  const CnnDims& d = p->view.cnn.dims;
  p->pixels.resize(static_cast<size_t>(d.image_height) * d.image_width * d.image_channels);
  for (size_t i = 0; i < p->pixels.size(); ++i) p->pixels[i] = static_cast<uint8_t>(pixel_step * i);
}

// A valid CNN blob whose action is not finite at run time: a noise factor of 3e38 (finite) times
// a Gaussian draw beyond 1.14 overflows. The step refuses it and writes the hold; the same step
// without noise succeeds. Float and int8 networks alike.
TEST(CnnPolicyStep, ANonFiniteActionIsRefusedWithTheHold) {
  for (bool int8 : {false, true}) {
    SCOPED_TRACE(int8 ? "int8" : "float");
    PreparedCnnBlob p;
    prepare_cnn_blob(cnn_base(int8).bytes(), 17, &p);
    if (HasFatalFailure()) return;
    const BlobView& view = p.view;
    const CnnWorkspace& ws = p.workspace;
    const CnnImage image = p.image();
    const uint32_t n = view.safety.joints;
    ASSERT_EQ(n, 2u);
    std::vector<float> x(view.layout.state_dim, 0.1f);
    const float theta[2] = {0.3f, -3.5f};  // joint 1 beyond its lower limit -3.1: held at it
    float action[2], inc[2], sp[2];
    ASSERT_EQ(cnn_policy_step(view, ws, image, x.data(), 0, theta, nullptr, nullptr, action, inc, sp, nullptr),
              Status::kOk);
    EXPECT_TRUE(std::isfinite(sp[0]) && std::isfinite(sp[1]));
    // A generator whose first draw is beyond 1.2 in magnitude, so that 3e38 eps_0 = +-Inf.
    Rng rng;
    for (uint64_t seed = 1;; ++seed) {
      rng_seed(&rng, seed);
      Rng probe = rng;
      if (std::fabs(rng_gaussian(&probe)) > 1.2f) break;
    }
    const float chol[4] = {3e38f, 0.0f, 0.0f, 0.01f};
    CnnStatus cnn_status = CnnStatus::kOk;
    EXPECT_EQ(cnn_policy_step(view, ws, image, x.data(), 0, theta, chol, &rng, action, inc, sp, &cnn_status),
              Status::kNonFiniteAction);
    EXPECT_EQ(cnn_status, CnnStatus::kOk);
    EXPECT_TRUE(std::isinf(action[0]));
    EXPECT_EQ(sp[0], 0.3f);
    EXPECT_EQ(inc[0], 0.0f);
    EXPECT_EQ(sp[1], view.safety.lower[1]);
    EXPECT_EQ(inc[1], view.safety.lower[1] - theta[1]);
  }
}

// cnn.phase_input: a network of J = 2n + 1 inputs whose last is the step's phase t / (T - 1)
// (T = 3 here). The step feeds it: the same state gives the network's output on [x[0 : 2n], t/2]
// at t = 0, 1, 2 (clamped beyond), and the phase changes the action. Float and int8.
TEST(CnnPolicyStep, ThePhaseInputIsTheControlStepsPhase) {
  for (bool int8 : {false, true}) {
    SCOPED_TRACE(int8 ? "int8" : "float");
    cnn::CnnArchitecture a = fuzzinput::small_cnn_architecture(2, 6, false, 4, 3);
    a.joint_dim = 5;
    std::vector<Section> sections = fuzzinput::split_sections(fuzzinput::cnn_blob(2, 1, a, int8, 23));
    write_u32_le(sections[5].second.data() + 8, 1);  // normalisation: phase_input
    PreparedCnnBlob p;
    prepare_cnn_blob(fuzzinput::assemble_blob(sections), 29, &p);
    if (HasFatalFailure()) return;
    const BlobView& view = p.view;
    const CnnWorkspace& ws = p.workspace;
    const CnnImage image = p.image();
    ASSERT_EQ(view.cnn.normalisation.phase_input, 1u);
    ASSERT_EQ(view.tvlg.horizon, 3u);
    std::vector<float> x(view.layout.state_dim);
    for (size_t k = 0; k < x.size(); ++k) x[k] = 0.2f - 0.05f * static_cast<float>(k);
    const float theta[2] = {0.1f, -0.2f};
    std::vector<std::vector<float>> actions;
    for (uint32_t t : {0u, 1u, 2u, 7u}) {
      float action[2], inc[2], sp[2];
      ASSERT_EQ(cnn_policy_step(view, ws, image, x.data(), t, theta, nullptr, nullptr, action, inc, sp, nullptr),
                Status::kOk);
      const float inputs[5] = {x[0], x[1], x[2], x[3], cnn_control_phase(t, 3)};
      float expected[2];
      ASSERT_EQ(cnn_infer(view.cnn, ws, image, inputs, expected), CnnStatus::kOk);
      EXPECT_EQ(action[0], expected[0]) << "t " << t;
      EXPECT_EQ(action[1], expected[1]) << "t " << t;
      actions.push_back({action[0], action[1]});
    }
    EXPECT_EQ(cnn_control_phase(1, 3), 0.5f);
    EXPECT_EQ(cnn_control_phase(7, 3), 1.0f);
    EXPECT_EQ(cnn_control_phase(0, 1), 0.0f);
    EXPECT_NE(actions[0], actions[2]);  // the phase reaches the network
    EXPECT_EQ(actions[2], actions[3]);  // beyond the horizon: the last step's phase
  }
}

// Int8 layout of the base model (C = 3, C1 = 4, C2 = 3, F1 = 4, J = 4, F2 = 5, A = 2):
//   48 quant table (5 x {scale, zero point}), padded to 48 bytes
//   96 conv1 weights (108, padded 112), 208 bias [4], 224 multiplier [4], 240 shift [4]
//   256 conv2 weights (108 -> 112), 368 bias, 384 multiplier, 400 shift [3, padded 16] ...
TEST(BadBlobs, CnnInt8Quantisation) {
  const CnnBlob c = cnn_base(true);
  const int at = static_cast<int>(c.cnn_offset);
  auto q = [&](uint32_t word, uint32_t v) { return cnn_with(c, 4, word, v); };
  for (uint32_t t = 0; t < kCnnQuantFeaturePoints; ++t) {  // a flatten network's five entries
    const uint32_t scale = 48 + 8 * t, zp = scale + 4;
    const std::string n = "tensor " + std::to_string(t);
    expect_rejected(n + " scale 0", q(scale, bits(0.0f)), {Status::kCnnSectionInvalid, at, "kNonPositiveScale"});
    expect_rejected(n + " scale -0", q(scale, bits(-0.0f)), {Status::kCnnSectionInvalid, at, "kNonPositiveScale"});
    expect_rejected(n + " scale -1", q(scale, bits(-1.0f)), {Status::kCnnSectionInvalid, at, "kNonPositiveScale"});
    expect_rejected(n + " scale NaN", q(scale, bits(kNaN)), {Status::kCnnSectionInvalid, at, "k"});
    expect_rejected(n + " scale Inf", q(scale, bits(kInf)), {Status::kCnnSectionInvalid, at, "k"});
    expect_rejected(n + " zero point 128", q(zp, 128), {Status::kCnnSectionInvalid, at, "kZeroPointOutOfRange"});
    expect_rejected(n + " zero point -129", q(zp, static_cast<uint32_t>(-129)), {Status::kCnnSectionInvalid, at, "kZeroPointOutOfRange"});
  }
  for (uint32_t shift : {240u, 252u, 400u}) {
    const std::string n = "shift at " + std::to_string(shift);
    expect_rejected(n + " = 1", q(shift, 1), {Status::kCnnSectionInvalid, at, "kShiftOutOfRange"});
    expect_rejected(n + " = -32", q(shift, static_cast<uint32_t>(-32)), {Status::kCnnSectionInvalid, at, "kShiftOutOfRange"});
    expect_rejected(n + " = 2^31-1", q(shift, 0x7fffffffu), {Status::kCnnSectionInvalid, at, "kShiftOutOfRange"});
    expect_rejected(n + " = -2^31", q(shift, 0x80000000u), {Status::kCnnSectionInvalid, at, "kShiftOutOfRange"});
  }
  for (uint32_t mult : {224u, 236u, 384u}) {
    const std::string n = "multiplier at " + std::to_string(mult);
    expect_rejected(n + " = 2^30-1", q(mult, (1u << 30) - 1), {Status::kCnnSectionInvalid, at, "kMultiplierOutOfRange"});
    expect_rejected(n + " = 0", q(mult, 0), {Status::kCnnSectionInvalid, at, "kMultiplierOutOfRange"});
    expect_rejected(n + " = -2^31", q(mult, 0x80000000u), {Status::kCnnSectionInvalid, at, "kMultiplierOutOfRange"});
  }
  // A weight of -128 (weights are symmetric in [-127, 127]).
  Bytes w = c.bytes();
  CnnBlob c2 = c;
  c2.sections[4].second[96 + 5] = 0x80;
  expect_rejected("conv1 weight -128", c2.bytes(), {Status::kCnnSectionInvalid, at, "kWeightOutOfRange"});
  // The fc3 output scale is the last array (A = 2 floats, padded to 16 bytes).
  const uint32_t out_scale = static_cast<uint32_t>(c.sections[4].second.size()) - 16;
  expect_rejected("fc3 output_scale 0", q(out_scale, bits(0.0f)), {Status::kCnnSectionInvalid, at, "k"});
  expect_rejected("fc3 output_scale NaN", q(out_scale + 4, bits(kNaN)), {Status::kCnnSectionInvalid, at, "k"});
}

}  // namespace
}  // namespace gpsplace
