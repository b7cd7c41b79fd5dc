#pragma once
// Status codes returned by every fallible runtime call. One code per distinct failure, so that a
// rejected blob or a fault names its cause (`status_name` gives a stable identifier for logs,
// CLIs and tests).
#include <stdint.h>

namespace gpsplace {

enum class Status : uint8_t {
  kOk = 0,
  // Arguments.
  kNullArgument,
  kArenaTooSmall,
  // Blob container (header, section table).
  kTruncated,             // the buffer is shorter than the header or than header.total_size
  kMisalignedBuffer,      // the blob buffer is not 4-byte aligned (float views need it)
  kBadMagic,
  kUnsupportedVersion,
  kBadHeaderSize,
  kBadCrc,
  kUnknownFlags,          // a flag bit this format version does not define is set
  kReservedNotZero,       // a reserved field is not zero
  kTooManySections,
  kSectionTableOutOfRange,
  kSectionOutOfRange,     // offset + length beyond total_size (computed without overflow)
  kSectionMisaligned,     // offset not a multiple of kSectionAlignment
  kSectionOverlap,        // two sections, or a section and the header/table, share bytes
  kUnknownSectionType,
  kUnsupportedSection,    // a reserved section type this runtime cannot execute (none in v1)
  kDuplicateSection,
  kMissingSection,
  kSectionLengthMismatch, // the length does not match the dimensions stored in the section
  // Section contents.
  kDimensionZero,
  kDimensionTooLarge,     // above a compile-time maximum in limits.hpp
  kHorizonMismatch,       // T differs between sections
  kConditionCountMismatch,
  kStateDimMismatch,      // dX != 2 n + 6 P of the state layout
  kActionDimMismatch,     // dU != number of joints
  kJointCountMismatch,    // safety limits and state layout disagree on n
  kPointCountMismatch,    // condition metadata and state layout disagree on P
  kNonFiniteValue,        // NaN or Inf in a float field
  kNonPositiveCholesky,   // a diagonal entry of L_t is <= 0
  kNonZeroUpperTriangle,  // L_t has a non-zero entry above the diagonal
  kBadJointLimits,        // lower > upper
  kNonPositiveIncrement,  // max |increment| <= 0
  // Executor.
  kConditionOutOfRange,
  kTimeOutOfRange,
  // Target loop.
  kInvalidTransition,     // the command is not allowed in the current loop state
  kSensorNonFinite,
  kSensorJointOutOfRange,
  kSensorVelocityTooHigh,
  kSensorTimeout,
  kFaulted,               // the loop is in fault; it holds its last safe setpoint until re-armed
  // CNN sections (appended so that the codes above keep their values). BlobError::field then
  // holds the CnnStatus name (cnn_status.hpp), e.g. "kShiftOutOfRange".
  kCnnSectionInvalid,     // the CNN policy or observation-normalisation section was rejected
  kNoCnnPolicy,           // a CNN step on a blob without the CNN sections
  kCnnInferenceFailed,    // cnn_infer refused its input (e.g. the image size; see its CnnStatus)
  kNonFiniteAction,       // the policy's action overflowed to NaN or Inf; the outputs hold theta
  kStatusCount            // not a status: the number of codes
};

// Stable identifier such as "kBadCrc"; "kUnknownStatus" for values outside the enum.
const char* status_name(Status status);

}  // namespace gpsplace
