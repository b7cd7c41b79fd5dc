// Names of the CNN status codes (cnn_status.hpp).
#include "gpsplace/cnn_status.hpp"

namespace gpsplace {

const char* cnn_status_name(CnnStatus status) {
  switch (status) {
    case CnnStatus::kOk: return "kOk";
    case CnnStatus::kNullArgument: return "kNullArgument";
    case CnnStatus::kMisalignedBuffer: return "kMisalignedBuffer";
    case CnnStatus::kArenaTooSmall: return "kArenaTooSmall";
    case CnnStatus::kImageSizeMismatch: return "kImageSizeMismatch";
    case CnnStatus::kMissingNormalisation: return "kMissingNormalisation";
    case CnnStatus::kTruncated: return "kTruncated";
    case CnnStatus::kSectionLengthMismatch: return "kSectionLengthMismatch";
    case CnnStatus::kUnknownNumericFormat: return "kUnknownNumericFormat";
    case CnnStatus::kReservedNotZero: return "kReservedNotZero";
    case CnnStatus::kPaddingNotZero: return "kPaddingNotZero";
    case CnnStatus::kDimensionZero: return "kDimensionZero";
    case CnnStatus::kDimensionTooLarge: return "kDimensionTooLarge";
    case CnnStatus::kBadPoolFlag: return "kBadPoolFlag";
    case CnnStatus::kImageTooSmall: return "kImageTooSmall";
    case CnnStatus::kNonFiniteValue: return "kNonFiniteValue";
    case CnnStatus::kNonPositiveScale: return "kNonPositiveScale";
    case CnnStatus::kZeroPointOutOfRange: return "kZeroPointOutOfRange";
    case CnnStatus::kWeightOutOfRange: return "kWeightOutOfRange";
    case CnnStatus::kMultiplierOutOfRange: return "kMultiplierOutOfRange";
    case CnnStatus::kShiftOutOfRange: return "kShiftOutOfRange";
    case CnnStatus::kAccumulatorOverflow: return "kAccumulatorOverflow";
    case CnnStatus::kConcatQuantisationMismatch: return "kConcatQuantisationMismatch";
    case CnnStatus::kHeadZeroPointNotZero: return "kHeadZeroPointNotZero";
    case CnnStatus::kHeadNeedsFeaturePoints: return "kHeadNeedsFeaturePoints";
    case CnnStatus::kNonPositiveStd: return "kNonPositiveStd";
    case CnnStatus::kNormalisationMismatch: return "kNormalisationMismatch";
    case CnnStatus::kUnknownImageFeatures: return "kUnknownImageFeatures";
    case CnnStatus::kBadSoftmaxGain: return "kBadSoftmaxGain";
    case CnnStatus::kBadSoftArgmaxTable: return "kBadSoftArgmaxTable";
    case CnnStatus::kBadPhaseInput: return "kBadPhaseInput";
    case CnnStatus::kStatusCount: break;
  }
  return "kUnknownCnnStatus";
}

}  // namespace gpsplace
