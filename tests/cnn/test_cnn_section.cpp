// Section validation (each malformed section has its own status), normalisation binding,
// arena sizing and preparation, and the image-size check of cnn_infer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "cnn/cnn_export.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn_test_util.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace::cnn::test {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void put_u32(std::vector<uint8_t>* b, size_t offset, uint32_t v) { std::memcpy(b->data() + offset, &v, 4); }
void put_i32(std::vector<uint8_t>* b, size_t offset, int32_t v) { std::memcpy(b->data() + offset, &v, 4); }
void put_f32(std::vector<uint8_t>* b, size_t offset, float v) { std::memcpy(b->data() + offset, &v, 4); }

CnnStatus validate(const std::vector<uint8_t>& bytes) {
  AlignedPayload p(bytes);
  CnnModelView m;
  return validate_cnn_section(p.data(), p.size(), &m);
}

CnnStatus validate_norm(const std::vector<uint8_t>& bytes) {
  AlignedPayload p(bytes);
  ObservationNormalisationView n;
  return validate_observation_normalisation_section(p.data(), p.size(), &n);
}

class CnnSectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    arch_ = small_architecture(8, false, 26);
    weights_ = random_weights(arch_, 11);
    norm_ = identity_normalisation(arch_);
    float_section_ = export_cnn_section_float32(weights_);
    const std::vector<uint8_t> images = random_images(arch_, 4, 12);
    const std::vector<float> joints = random_joints(arch_, 4, 13);
    std::string error;
    ASSERT_TRUE(quantise_cnn(weights_, norm_, images.data(), joints.data(), 4, &model_, &error))
        << error;
    int8_section_ = export_cnn_section_int8(model_, &error);
    ASSERT_FALSE(int8_section_.empty()) << error;
  }

  // Byte offsets inside the int8 section of this architecture.
  size_t conv1_weights_offset() const {
    return kCnnSectionHeaderBytes +
           cnn_padded_bytes(cnn_quant_tensor_count(arch_.dims()) * kCnnQuantEntryBytes);
  }
  size_t conv1_bias_offset() const {
    return conv1_weights_offset() + cnn_padded_bytes(cnn_conv1_weight_count(arch_.dims()));
  }
  size_t conv1_multiplier_offset() const {
    return conv1_bias_offset() + cnn_padded_bytes(4ull * arch_.conv1_channels);
  }
  size_t conv1_shift_offset() const {
    return conv1_multiplier_offset() + cnn_padded_bytes(4ull * arch_.conv1_channels);
  }

  CnnArchitecture arch_;
  CnnFloatWeights weights_;
  ObservationNormalisation norm_;
  CnnInt8Model model_;
  std::vector<uint8_t> float_section_, int8_section_;
};

TEST_F(CnnSectionTest, ValidSectionsPassAndViewHoldsDims) {
  AlignedPayload p(float_section_);
  CnnModelView m;
  ASSERT_EQ(validate_cnn_section(p.data(), p.size(), &m), CnnStatus::kOk);
  EXPECT_EQ(m.format, CnnNumericFormat::kFloat32);
  EXPECT_EQ(m.dims.image_height, 8u);
  EXPECT_EQ(m.dims.fc1_outputs, 26u);
  EXPECT_EQ(p.size(), cnn_float_section_bytes(arch_.dims()));
  EXPECT_EQ(validate(int8_section_), CnnStatus::kOk);
  EXPECT_EQ(int8_section_.size(), cnn_int8_section_bytes(arch_.dims()));
}

TEST_F(CnnSectionTest, RejectsArgumentsAndStructure) {
  CnnModelView m;
  EXPECT_EQ(validate_cnn_section(nullptr, 100, &m), CnnStatus::kNullArgument);
  AlignedPayload p(float_section_);
  EXPECT_EQ(validate_cnn_section(p.data() + 1, p.size() - 1, &m), CnnStatus::kMisalignedBuffer);
  EXPECT_EQ(validate_cnn_section(p.data(), 40, &m), CnnStatus::kTruncated);

  std::vector<uint8_t> b = float_section_;
  put_u32(&b, cnn_header_offset::kNumericFormat, 7);
  EXPECT_EQ(validate(b), CnnStatus::kUnknownNumericFormat);
  b = float_section_;
  put_u32(&b, cnn_header_offset::kImageFeatures, 2);
  EXPECT_EQ(validate(b), CnnStatus::kUnknownImageFeatures);
  b = float_section_;
  put_u32(&b, cnn_header_offset::kImageFeatures, kCnnFeaturesSoftArgmax);  // a flatten payload
  EXPECT_EQ(validate(b), CnnStatus::kSectionLengthMismatch);
  b = float_section_;
  put_u32(&b, cnn_header_offset::kConv1Channels, 0);
  EXPECT_EQ(validate(b), CnnStatus::kDimensionZero);
  b = float_section_;
  put_u32(&b, cnn_header_offset::kConv1Channels, kCnnMaxConvChannels + 1);
  EXPECT_EQ(validate(b), CnnStatus::kDimensionTooLarge);
  b = float_section_;
  put_u32(&b, cnn_header_offset::kImageWidth, kCnnMaxImageSide + 1);
  EXPECT_EQ(validate(b), CnnStatus::kDimensionTooLarge);
  b = float_section_;
  put_u32(&b, cnn_header_offset::kPoolAfterConv2, 2);
  EXPECT_EQ(validate(b), CnnStatus::kBadPoolFlag);
  b = float_section_;
  put_u32(&b, cnn_header_offset::kImageHeight, 1);
  EXPECT_EQ(validate(b), CnnStatus::kImageTooSmall);
  b = float_section_;
  put_u32(&b, cnn_header_offset::kFc2Outputs, 21);  // dims consistent, length not
  EXPECT_EQ(validate(b), CnnStatus::kSectionLengthMismatch);
  b = float_section_;
  b.resize(b.size() - 16);
  EXPECT_EQ(validate(b), CnnStatus::kSectionLengthMismatch);
  b = float_section_;
  b.back() = 1;  // fc3 bias: 6 floats, 8 bytes of padding at the end
  EXPECT_EQ(validate(b), CnnStatus::kPaddingNotZero);
}

TEST_F(CnnSectionTest, RejectsNonFiniteFloatWeights) {
  std::vector<uint8_t> b = float_section_;
  put_f32(&b, kCnnSectionHeaderBytes + 40, kNaN);
  EXPECT_EQ(validate(b), CnnStatus::kNonFiniteValue);
  b = float_section_;
  put_f32(&b, b.size() - 12, std::numeric_limits<float>::infinity());  // last fc3 bias
  EXPECT_EQ(validate(b), CnnStatus::kNonFiniteValue);
}

TEST_F(CnnSectionTest, RejectsBadQuantisationParameters) {
  std::vector<uint8_t> b = int8_section_;
  put_f32(&b, kCnnSectionHeaderBytes + kCnnQuantConv1Out * kCnnQuantEntryBytes, -1.0f);
  EXPECT_EQ(validate(b), CnnStatus::kNonPositiveScale);
  b = int8_section_;
  put_f32(&b, kCnnSectionHeaderBytes, kNaN);
  EXPECT_EQ(validate(b), CnnStatus::kNonPositiveScale);
  b = int8_section_;
  put_i32(&b, kCnnSectionHeaderBytes + kCnnQuantFc2Out * kCnnQuantEntryBytes + 4, 200);
  EXPECT_EQ(validate(b), CnnStatus::kZeroPointOutOfRange);
  b = int8_section_;
  b[conv1_weights_offset() + 5] = 0x80;  // -128
  EXPECT_EQ(validate(b), CnnStatus::kWeightOutOfRange);
  b = int8_section_;
  put_i32(&b, conv1_multiplier_offset() + 4, (1 << 30) - 1);
  EXPECT_EQ(validate(b), CnnStatus::kMultiplierOutOfRange);
  b = int8_section_;
  put_i32(&b, conv1_shift_offset(), 1);
  EXPECT_EQ(validate(b), CnnStatus::kShiftOutOfRange);
  b = int8_section_;
  put_i32(&b, conv1_shift_offset(), -32);
  EXPECT_EQ(validate(b), CnnStatus::kShiftOutOfRange);
  b = int8_section_;
  put_i32(&b, conv1_bias_offset(), INT32_MAX - 10);
  EXPECT_EQ(validate(b), CnnStatus::kAccumulatorOverflow);
  b = int8_section_;
  put_f32(&b, b.size() - 8 - 4 * arch_.action_dim + 4, 0.0f);  // fc3 output_scale[1]
  EXPECT_EQ(validate(b), CnnStatus::kNonPositiveScale);
}

TEST(CnnSectionNoFc1, ConcatMustShareConv2Quantisation) {
  const CnnArchitecture a = small_architecture(8, true, 0);
  const CnnFloatWeights w = random_weights(a, 21);
  const std::vector<uint8_t> images = random_images(a, 2, 22);
  const std::vector<float> joints = random_joints(a, 2, 23);
  CnnInt8Model m;
  std::string error;
  ASSERT_TRUE(quantise_cnn(w, identity_normalisation(a), images.data(), joints.data(), 2, &m, &error));
  std::vector<uint8_t> b = export_cnn_section_int8(m, &error);
  ASSERT_EQ(validate(b), CnnStatus::kOk);
  put_i32(&b, kCnnSectionHeaderBytes + kCnnQuantConcat * kCnnQuantEntryBytes + 4,
          m.tensors[kCnnQuantConcat].zero_point + 1);
  EXPECT_EQ(validate(b), CnnStatus::kConcatQuantisationMismatch);
}

// Soft-argmax sections: the float gain and the int8 exp table are checked, the table has a
// feature-point entry, and without FC1 the feature points must share the concat's parameters.
TEST(CnnSectionSoftArgmax, GainTableAndFeaturePointQuantisationAreValidated) {
  for (const uint32_t fc1 : {26u, 0u}) {
    const CnnArchitecture a = soft_argmax_architecture(8, false, fc1);
    const CnnDims d = a.dims();
    const CnnFloatWeights w = random_weights(a, 31);
    const std::vector<uint8_t> images = random_images(a, 3, 32);
    const std::vector<float> joints = random_joints(a, 3, 33);
    CnnInt8Model m;
    std::string error;
    ASSERT_TRUE(quantise_cnn(w, identity_normalisation(a), images.data(), joints.data(), 3, &m, &error)) << error;
    const std::vector<uint8_t> f = export_cnn_section_float32(w);
    const std::vector<uint8_t> q = export_cnn_section_int8(m, &error);
    ASSERT_EQ(f.size(), cnn_float_section_bytes(d));
    ASSERT_EQ(q.size(), cnn_int8_section_bytes(d));
    AlignedPayload pf(f), pq(q);
    CnnModelView view;
    ASSERT_EQ(validate_cnn_section(pf.data(), pf.size(), &view), CnnStatus::kOk);
    EXPECT_EQ(view.dims.image_features, kCnnFeaturesSoftArgmax);
    EXPECT_EQ(*view.softmax_gain_f32, 2.5f);
    ASSERT_EQ(validate_cnn_section(pq.data(), pq.size(), &view), CnnStatus::kOk);
    EXPECT_EQ(view.soft_argmax_table[0], kCnnSoftArgmaxTableOne);
    EXPECT_LT(view.soft_argmax_table[255], view.soft_argmax_table[1]);
    EXPECT_EQ(view.quant[kCnnQuantFeaturePoints].scale, m.tensors[kCnnQuantFeaturePoints].scale);

    // Float: the gain follows conv2's bias.
    const size_t gain = kCnnSectionHeaderBytes + cnn_padded_bytes(4 * cnn_conv1_weight_count(d)) +
                        cnn_padded_bytes(4ull * a.conv1_channels) + cnn_padded_bytes(4 * cnn_conv2_weight_count(d)) +
                        cnn_padded_bytes(4ull * a.conv2_channels);
    for (const float bad : {0.0f, -1.0f, kNaN, std::numeric_limits<float>::infinity()}) {
      std::vector<uint8_t> b = f;
      put_f32(&b, gain, bad);
      EXPECT_EQ(validate(b), CnnStatus::kBadSoftmaxGain) << bad;
    }
    std::vector<uint8_t> b = f;
    put_u32(&b, gain + 4, 1);  // padding after the gain
    EXPECT_EQ(validate(b), CnnStatus::kPaddingNotZero);

    // Int8: the table follows conv2's shifts.
    const size_t table = kCnnSectionHeaderBytes + cnn_padded_bytes(6 * kCnnQuantEntryBytes) +
                         cnn_int8_layer_bytes(cnn_conv1_weight_count(d), a.conv1_channels) +
                         cnn_int8_layer_bytes(cnn_conv2_weight_count(d), a.conv2_channels);
    b = q;
    put_u32(&b, table, kCnnSoftArgmaxTableOne + 1);
    EXPECT_EQ(validate(b), CnnStatus::kBadSoftArgmaxTable);
    b = q;
    put_u32(&b, table + 4 * 100, kCnnSoftArgmaxTableOne);  // rises again
    EXPECT_EQ(validate(b), CnnStatus::kBadSoftArgmaxTable);
    b = q;
    put_i32(&b, kCnnSectionHeaderBytes + kCnnQuantFeaturePoints * kCnnQuantEntryBytes + 4,
            m.tensors[kCnnQuantFeaturePoints].zero_point == 127 ? 126 : m.tensors[kCnnQuantFeaturePoints].zero_point + 1);
    EXPECT_EQ(validate(b), fc1 ? CnnStatus::kOk : CnnStatus::kConcatQuantisationMismatch) << fc1;
  }
  // A soft-argmax map needs two pixels a side: 3x3 image -> 1x1 map.
  CnnArchitecture tiny = soft_argmax_architecture(8, false, 26);
  std::vector<uint8_t> b = export_cnn_section_float32(random_weights(tiny, 34));
  put_u32(&b, cnn_header_offset::kImageHeight, 3);
  EXPECT_EQ(validate(b), CnnStatus::kImageTooSmall);
}

TEST_F(CnnSectionTest, NormalisationSectionAndBinding) {
  ObservationNormalisation n = identity_normalisation(arch_);
  EXPECT_EQ(validate_norm(export_observation_normalisation_section(n)), CnnStatus::kOk);
  ObservationNormalisationView nv;
  EXPECT_EQ(validate_observation_normalisation_section(nullptr, 0, &nv), CnnStatus::kNullArgument);
  std::vector<uint8_t> b = export_observation_normalisation_section(n);
  EXPECT_EQ(validate_observation_normalisation_section(AlignedPayload(b).data(), 8, &nv),
            CnnStatus::kTruncated);
  put_u32(&b, 12, 1);
  EXPECT_EQ(validate_norm(b), CnnStatus::kReservedNotZero);
  b = export_observation_normalisation_section(n);
  put_u32(&b, 8, 2);  // phase_input is 0 or 1
  EXPECT_EQ(validate_norm(b), CnnStatus::kBadPhaseInput);
  n.phase_input = true;  // exported in word 8, read back by the validator
  b = export_observation_normalisation_section(n);
  ASSERT_EQ(validate_observation_normalisation_section(AlignedPayload(b).data(), static_cast<uint32_t>(b.size()), &nv),
            CnnStatus::kOk);
  EXPECT_EQ(nv.phase_input, 1u);
  n.phase_input = false;
  b = export_observation_normalisation_section(n);
  put_u32(&b, 0, 0);
  EXPECT_EQ(validate_norm(b), CnnStatus::kDimensionZero);
  put_u32(&b, 0, kCnnMaxJointDim + 1);
  EXPECT_EQ(validate_norm(b), CnnStatus::kDimensionTooLarge);
  b = export_observation_normalisation_section(n);
  b.resize(b.size() - 16);
  EXPECT_EQ(validate_norm(b), CnnStatus::kSectionLengthMismatch);
  n.joint_std[3] = 0.0f;
  EXPECT_EQ(validate_norm(export_observation_normalisation_section(n)), CnnStatus::kNonPositiveStd);
  n = identity_normalisation(arch_);
  n.image_mean[1] = kNaN;
  EXPECT_EQ(validate_norm(export_observation_normalisation_section(n)), CnnStatus::kNonFiniteValue);

  // Binding: the joint dimension must agree.
  CnnArchitecture other = arch_;
  other.joint_dim = 10;
  AlignedPayload np(export_observation_normalisation_section(identity_normalisation(other)));
  ASSERT_EQ(validate_observation_normalisation_section(np.data(), np.size(), &nv), CnnStatus::kOk);
  AlignedPayload cp(float_section_);
  CnnModelView m;
  ASSERT_EQ(validate_cnn_section(cp.data(), cp.size(), &m), CnnStatus::kOk);
  EXPECT_EQ(cnn_attach_normalisation(&m, nv), CnnStatus::kNormalisationMismatch);
  EXPECT_FALSE(m.has_normalisation);
}

// The 16-bit head (kCnnFormatInt8Head16): its concat and FC2 output must be symmetric, a
// flattened map without FC1 cannot feed it, and its accumulator bound is for |x| <= 32768, so an
// int8 section whose FC2 passes at 128 can fail at 16 bits.
TEST(CnnSectionHead16, ZeroPointsFeaturesAndAccumulatorsAreValidated) {
  const CnnArchitecture a = small_architecture(8, false, 26);
  const CnnFloatWeights w = random_weights(a, 41);
  const std::vector<uint8_t> images = random_images(a, 3, 42);
  const std::vector<float> joints = random_joints(a, 3, 43);
  CnnInt8Model m;
  std::string error;
  QuantisationOptions options;
  options.head_bits = 16;
  ASSERT_TRUE(quantise_cnn(w, identity_normalisation(a), images.data(), joints.data(), 3, &m, &error, options))
      << error;
  const std::vector<uint8_t> q = export_cnn_section_int8(m, &error);
  ASSERT_EQ(q.size(), cnn_int8_section_bytes(a.dims()));  // the same arrays as int8
  AlignedPayload p(q);
  CnnModelView view;
  ASSERT_EQ(validate_cnn_section(p.data(), p.size(), &view), CnnStatus::kOk);
  EXPECT_EQ(view.format, CnnNumericFormat::kInt8Head16);
  EXPECT_STREQ(cnn_numeric_format_name(view.format), "int8_head16");
  for (const uint32_t tensor : {uint32_t{kCnnQuantConcat}, uint32_t{kCnnQuantFc2Out}}) {
    std::vector<uint8_t> b = q;
    put_i32(&b, kCnnSectionHeaderBytes + tensor * kCnnQuantEntryBytes + 4, 1);
    EXPECT_EQ(validate(b), CnnStatus::kHeadZeroPointNotZero) << tensor;
  }
  // An 8-bit section relabelled: its asymmetric concat is refused.
  CnnInt8Model m8;
  ASSERT_TRUE(quantise_cnn(w, identity_normalisation(a), images.data(), joints.data(), 3, &m8, &error));
  std::vector<uint8_t> b = export_cnn_section_int8(m8, &error);
  ASSERT_EQ(validate(b), CnnStatus::kOk);
  ASSERT_NE(m8.tensors[kCnnQuantConcat].zero_point, 0);
  put_u32(&b, cnn_header_offset::kNumericFormat, kCnnFormatInt8Head16);
  EXPECT_EQ(validate(b), CnnStatus::kHeadZeroPointNotZero);
  // FC2's bias near 2^31 with a full row of 127s: within int32 at |x| <= 128, not at 32768.
  b = q;
  const CnnDims d = a.dims();
  const size_t fc2_weights = kCnnSectionHeaderBytes + cnn_padded_bytes(5 * kCnnQuantEntryBytes) +
                             cnn_int8_layer_bytes(cnn_conv1_weight_count(d), a.conv1_channels) +
                             cnn_int8_layer_bytes(cnn_conv2_weight_count(d), a.conv2_channels) +
                             cnn_int8_layer_bytes(cnn_fc1_weight_count(d), a.fc1_outputs);
  for (uint32_t k = 0; k < cnn_concat_inputs(d); ++k) b[fc2_weights + k] = 127;
  const int32_t headroom = static_cast<int32_t>(cnn_concat_inputs(d)) * 127 * 1000;  // 128 < 1000 < 32768
  put_i32(&b, fc2_weights + cnn_padded_bytes(cnn_fc2_weight_count(d)), INT32_MAX - headroom);
  EXPECT_EQ(validate(b), CnnStatus::kAccumulatorOverflow);
  put_u32(&b, cnn_header_offset::kNumericFormat, kCnnFormatInt8);
  put_i32(&b, kCnnSectionHeaderBytes + kCnnQuantConcat * kCnnQuantEntryBytes + 4, 0);
  EXPECT_EQ(validate(b), CnnStatus::kOk);  // the same arrays pass as int8
  // No FC1 and flattened features.
  const CnnArchitecture flat = small_architecture(8, true, 0);
  CnnInt8Model mf;
  const std::vector<uint8_t> flat_images = random_images(flat, 2, 44);
  const std::vector<float> flat_joints = random_joints(flat, 2, 45);
  ASSERT_TRUE(quantise_cnn(random_weights(flat, 46), identity_normalisation(flat), flat_images.data(),
                           flat_joints.data(), 2, &mf, &error));
  b = export_cnn_section_int8(mf, &error);
  put_u32(&b, cnn_header_offset::kNumericFormat, kCnnFormatInt8Head16);
  for (const uint32_t tensor : {uint32_t{kCnnQuantConv2Out}, uint32_t{kCnnQuantConcat}, uint32_t{kCnnQuantFc2Out}}) {
    put_i32(&b, kCnnSectionHeaderBytes + tensor * kCnnQuantEntryBytes + 4, 0);
  }
  EXPECT_EQ(validate(b), CnnStatus::kHeadNeedsFeaturePoints);
  put_u32(&b, cnn_header_offset::kNumericFormat, 4);
  EXPECT_EQ(validate(b), CnnStatus::kUnknownNumericFormat);
}

TEST(CnnArena, TableIBytesMatchTheBufferPlan) {
  // Table I at 200x200, worked by hand: ping max(200*200*3, 100*100*12) = 120000 elements,
  // pong max(200*200*12, 100*100*10) = 480000, concat 26 + 12 = 38, fc2 20, lut 3*256; each
  // rounded up to 16 bytes, plus 15 bytes of alignment slack.
  CnnModelView m{};
  m.dims = CnnArchitecture::table_i().dims();
  m.format = CnnNumericFormat::kFloat32;
  EXPECT_EQ(cnn_arena_bytes(m), 480000u + 1920000u + 160u + 80u + 3072u + 15u);
  // Int8 adds the conv scratch (cnn_conv_s8_scratch.hpp), the larger of the two convs. Conv2
  // (100 wide, 12 -> 10): q15 weights 10*108*2 = 2160, requantisation 10*20 = 200, window
  // 3*(102*12)*2 = 7344, columns 2*108*2 = 432: 10136 bytes, 10144 rounded to 16 (Conv1, 200 wide,
  // 3 -> 12: 672 + 240 + 3640 + 112 = 4664).
  m.format = CnnNumericFormat::kInt8;
  EXPECT_EQ(cnn_conv3x3_s8_scratch_bytes(200, 3, 12), 4664u);
  EXPECT_EQ(cnn_conv3x3_s8_scratch_bytes(100, 12, 10), 10136u);
  EXPECT_EQ(cnn_arena_bytes(m), 120000u + 480000u + 48u + 32u + 768u + 10144u + 15u);
  // The 16-bit head: concat 38 * 2 = 76 -> 80 bytes, fc2 20 * 2 = 40 -> 48.
  m.format = CnnNumericFormat::kInt8Head16;
  EXPECT_EQ(cnn_arena_bytes(m), 120000u + 480000u + 80u + 48u + 768u + 10144u + 15u);
  m.format = CnnNumericFormat::kInt8;
  // IV.A.3: pool2 output 50*50*10 fits in ping; concat 15 + 12 = 27.
  m.dims = CnnArchitecture::section_iv_a3().dims();
  EXPECT_EQ(cnn_arena_bytes(m), 120000u + 480000u + 32u + 32u + 768u + 10144u + 15u);
}

TEST_F(CnnSectionTest, PrepareNeedsNormalisationAndEnoughArena) {
  for (const std::vector<uint8_t>* section : {&float_section_, &int8_section_}) {
    AlignedPayload p(*section);
    CnnModelView m;
    ASSERT_EQ(validate_cnn_section(p.data(), p.size(), &m), CnnStatus::kOk);
    const size_t bytes = cnn_arena_bytes(m);
    std::vector<uint8_t> arena(bytes + 1);
    CnnWorkspace ws;
    EXPECT_EQ(cnn_prepare(m, arena.data(), bytes, &ws), CnnStatus::kMissingNormalisation);
    AlignedPayload np(export_observation_normalisation_section(norm_));
    ObservationNormalisationView nv;
    ASSERT_EQ(validate_observation_normalisation_section(np.data(), np.size(), &nv), CnnStatus::kOk);
    ASSERT_EQ(cnn_attach_normalisation(&m, nv), CnnStatus::kOk);
    EXPECT_EQ(cnn_prepare(m, nullptr, bytes, &ws), CnnStatus::kNullArgument);
    // Every base alignment works with exactly cnn_arena_bytes, none with one byte less.
    for (size_t shift = 0; shift < 16; ++shift) {
      std::vector<uint8_t> mem(bytes + 16);
      uint8_t* base = mem.data() + ((16 - reinterpret_cast<uintptr_t>(mem.data()) % 16) % 16) + shift;
      EXPECT_EQ(cnn_prepare(m, base, bytes, &ws), CnnStatus::kOk) << shift;
      EXPECT_GE(static_cast<uint8_t*>(ws.ping), base);
      EXPECT_EQ(reinterpret_cast<uintptr_t>(ws.ping) % 16, 0u);
      const size_t needed = (16 - shift) % 16 + (bytes - kCnnArenaAlignmentSlack);
      EXPECT_LE(needed, bytes);
      EXPECT_EQ(cnn_prepare(m, base, needed, &ws), CnnStatus::kOk) << shift;
      EXPECT_EQ(cnn_prepare(m, base, needed - 1, &ws), CnnStatus::kArenaTooSmall) << shift;
    }
    ASSERT_EQ(cnn_prepare(m, arena.data(), bytes, &ws), CnnStatus::kOk);
    const std::vector<uint8_t> image(8 * 8 * 3, 100);
    const std::vector<float> joints(12, 0.1f);
    float action[6];
    EXPECT_EQ(cnn_infer(m, ws, CnnImage{image.data(), 8, 8, 3}, joints.data(), action), CnnStatus::kOk);
    EXPECT_EQ(cnn_infer(m, ws, CnnImage{image.data(), 8, 7, 3}, joints.data(), action),
              CnnStatus::kImageSizeMismatch);
    EXPECT_EQ(cnn_infer(m, ws, CnnImage{image.data(), 16, 4, 3}, joints.data(), action),
              CnnStatus::kImageSizeMismatch);
    EXPECT_EQ(cnn_infer(m, ws, CnnImage{image.data(), 8, 8, 1}, joints.data(), action),
              CnnStatus::kImageSizeMismatch);
    EXPECT_EQ(cnn_infer(m, ws, CnnImage{nullptr, 8, 8, 3}, joints.data(), action),
              CnnStatus::kNullArgument);
  }
}

TEST(CnnStatusNames, EveryCodeHasAUniqueName) {
  std::vector<std::string> names;
  for (int s = 0; s < static_cast<int>(CnnStatus::kStatusCount); ++s) {
    const std::string n = cnn_status_name(static_cast<CnnStatus>(s));
    EXPECT_NE(n, "kUnknownCnnStatus");
    for (const std::string& other : names) EXPECT_NE(n, other);
    names.push_back(n);
  }
  EXPECT_STREQ(cnn_status_name(CnnStatus::kStatusCount), "kUnknownCnnStatus");
}

}  // namespace
}  // namespace gpsplace::cnn::test
