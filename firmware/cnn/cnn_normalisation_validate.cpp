// Validation of a kSectionObservationNormalisation payload and its binding to a CNN model
// (cnn.hpp, layout in cnn_section.hpp).
#include "cnn_section_reader.hpp"
#include "gpsplace/cnn.hpp"

namespace gpsplace {
namespace {

CnnStatus take_std(cnn_detail::SectionReader* reader, uint32_t count, const float** out) {
  const CnnStatus s = reader->take_array(count, out);
  if (s != CnnStatus::kOk) return s;
  if (!all_finite(*out, count)) return CnnStatus::kNonFiniteValue;
  for (uint32_t i = 0; i < count; ++i) {
    if (!((*out)[i] > 0.0f)) return CnnStatus::kNonPositiveStd;
  }
  return CnnStatus::kOk;
}

CnnStatus take_mean(cnn_detail::SectionReader* reader, uint32_t count, const float** out) {
  const CnnStatus s = reader->take_array(count, out);
  if (s != CnnStatus::kOk) return s;
  return all_finite(*out, count) ? CnnStatus::kOk : CnnStatus::kNonFiniteValue;
}

}  // namespace

CnnStatus validate_observation_normalisation_section(const uint8_t* payload, uint32_t length,
                                                     ObservationNormalisationView* out) {
  if (payload == nullptr || out == nullptr) return CnnStatus::kNullArgument;
  if ((reinterpret_cast<uintptr_t>(payload) & 3u) != 0) return CnnStatus::kMisalignedBuffer;
  if (length < kCnnNormalisationHeaderBytes) return CnnStatus::kTruncated;
  ObservationNormalisationView v;
  v.joint_dim = cnn_detail::read_u32(payload);
  v.image_channels = cnn_detail::read_u32(payload + 4);
  v.phase_input = cnn_detail::read_u32(payload + 8);
  if (cnn_detail::read_u32(payload + 12) != 0) return CnnStatus::kReservedNotZero;
  if (v.phase_input > 1) return CnnStatus::kBadPhaseInput;
  if (v.joint_dim == 0 || v.image_channels == 0) return CnnStatus::kDimensionZero;
  if (v.joint_dim < 2 && v.phase_input == 1) return CnnStatus::kDimensionZero;  // no input from x
  if (v.joint_dim > kCnnMaxJointDim || v.image_channels > kCnnMaxImageChannels) {
    return CnnStatus::kDimensionTooLarge;
  }
  if (cnn_normalisation_section_bytes(v.joint_dim, v.image_channels) != length) {
    return CnnStatus::kSectionLengthMismatch;
  }
  cnn_detail::SectionReader reader(payload, kCnnNormalisationHeaderBytes);
  CnnStatus s = take_mean(&reader, v.joint_dim, &v.joint_mean);
  if (s == CnnStatus::kOk) s = take_std(&reader, v.joint_dim, &v.joint_std);
  if (s == CnnStatus::kOk) s = take_mean(&reader, v.image_channels, &v.image_mean);
  if (s == CnnStatus::kOk) s = take_std(&reader, v.image_channels, &v.image_std);
  if (s != CnnStatus::kOk) return s;
  *out = v;
  return CnnStatus::kOk;
}

CnnStatus cnn_attach_normalisation(CnnModelView* model, const ObservationNormalisationView& norm) {
  if (model == nullptr) return CnnStatus::kNullArgument;
  if (norm.joint_dim != model->dims.joint_dim ||
      norm.image_channels != model->dims.image_channels) {
    return CnnStatus::kNormalisationMismatch;
  }
  model->normalisation = norm;
  model->has_normalisation = true;
  return CnnStatus::kOk;
}

}  // namespace gpsplace
