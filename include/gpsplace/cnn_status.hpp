#pragma once
// Status codes of the CNN policy runtime (cnn_section.hpp, cnn.hpp). The blob-wide Status enum
// (status.hpp) has no codes for quantisation parameters, image sizes or normalisation, so the
// CNN sections report through their own enum: one code per distinct failure, so that a rejected
// section names its cause.
#include <stdint.h>

namespace gpsplace {

enum class CnnStatus : uint8_t {
  kOk = 0,
  // Arguments.
  kNullArgument,
  kMisalignedBuffer,        // payload not 4-byte aligned (floats and int32 are read in place)
  kArenaTooSmall,
  kImageSizeMismatch,       // the caller's image dims differ from the model's input dims
  kMissingNormalisation,    // cnn_prepare before cnn_attach_normalisation
  // Section structure.
  kTruncated,               // shorter than the fixed header
  kSectionLengthMismatch,   // length differs from the size implied by the dimensions
  kUnknownNumericFormat,    // header word 0 is not float32, int8 or int8 with a 16-bit head
  kReservedNotZero,         // a reserved word of the normalisation section is not 0
  kPaddingNotZero,          // alignment padding between arrays is not zero
  kDimensionZero,
  kDimensionTooLarge,       // above a maximum in cnn_section.hpp
  kBadPoolFlag,             // pool_after_conv2 is neither 0 nor 1
  kImageTooSmall,           // pooling would leave an empty feature map
  // Section contents.
  kNonFiniteValue,          // NaN or Inf in a float array
  kNonPositiveScale,        // a quantisation scale is <= 0 (or not finite)
  kZeroPointOutOfRange,     // outside [-128, 127]
  kWeightOutOfRange,        // int8 weight -128: weights are symmetric in [-127, 127]
  kMultiplierOutOfRange,    // requantisation multiplier outside [2^30, 2^31 - 1]
  kShiftOutOfRange,         // requantisation shift outside [kCnnMinShift, kCnnMaxShift]
  kAccumulatorOverflow,     // the worst-case int32 accumulator of an output would overflow
  kConcatQuantisationMismatch,  // without FC1, conv2's output params must equal the concat's
  // Observation normalisation.
  kNonPositiveStd,
  kNormalisationMismatch,   // joint_dim or image channels differ between the two sections
  // Spatial soft-argmax image features.
  kUnknownImageFeatures,    // header word image_features is neither flatten nor soft-argmax
  kBadSoftmaxGain,          // the float soft-argmax gain beta is not > 0
  kBadSoftArgmaxTable,      // the int8 exp table does not start at 2^24 or increases
  kBadPhaseInput,           // the normalisation section's phase_input is neither 0 nor 1
  // The 16-bit head (kCnnFormatInt8Head16).
  kHeadZeroPointNotZero,    // the concat's or FC2 output's zero point is not 0 (int16 symmetric)
  kHeadNeedsFeaturePoints,  // no FC1 and flattened features: an int8 map cannot be the int16 concat
  kStatusCount              // not a status: the number of codes
};

// Stable identifier such as "kShiftOutOfRange"; "kUnknownCnnStatus" for values outside the enum.
const char* cnn_status_name(CnnStatus status);

}  // namespace gpsplace
