// Names of the status codes (status.hpp).
#include "gpsplace/status.hpp"

namespace gpsplace {

const char* status_name(Status status) {
  switch (status) {
    case Status::kOk: return "kOk";
    case Status::kNullArgument: return "kNullArgument";
    case Status::kArenaTooSmall: return "kArenaTooSmall";
    case Status::kTruncated: return "kTruncated";
    case Status::kMisalignedBuffer: return "kMisalignedBuffer";
    case Status::kBadMagic: return "kBadMagic";
    case Status::kUnsupportedVersion: return "kUnsupportedVersion";
    case Status::kBadHeaderSize: return "kBadHeaderSize";
    case Status::kBadCrc: return "kBadCrc";
    case Status::kUnknownFlags: return "kUnknownFlags";
    case Status::kReservedNotZero: return "kReservedNotZero";
    case Status::kTooManySections: return "kTooManySections";
    case Status::kSectionTableOutOfRange: return "kSectionTableOutOfRange";
    case Status::kSectionOutOfRange: return "kSectionOutOfRange";
    case Status::kSectionMisaligned: return "kSectionMisaligned";
    case Status::kSectionOverlap: return "kSectionOverlap";
    case Status::kUnknownSectionType: return "kUnknownSectionType";
    case Status::kUnsupportedSection: return "kUnsupportedSection";
    case Status::kDuplicateSection: return "kDuplicateSection";
    case Status::kMissingSection: return "kMissingSection";
    case Status::kSectionLengthMismatch: return "kSectionLengthMismatch";
    case Status::kDimensionZero: return "kDimensionZero";
    case Status::kDimensionTooLarge: return "kDimensionTooLarge";
    case Status::kHorizonMismatch: return "kHorizonMismatch";
    case Status::kConditionCountMismatch: return "kConditionCountMismatch";
    case Status::kStateDimMismatch: return "kStateDimMismatch";
    case Status::kActionDimMismatch: return "kActionDimMismatch";
    case Status::kJointCountMismatch: return "kJointCountMismatch";
    case Status::kPointCountMismatch: return "kPointCountMismatch";
    case Status::kNonFiniteValue: return "kNonFiniteValue";
    case Status::kNonPositiveCholesky: return "kNonPositiveCholesky";
    case Status::kNonZeroUpperTriangle: return "kNonZeroUpperTriangle";
    case Status::kBadJointLimits: return "kBadJointLimits";
    case Status::kNonPositiveIncrement: return "kNonPositiveIncrement";
    case Status::kConditionOutOfRange: return "kConditionOutOfRange";
    case Status::kTimeOutOfRange: return "kTimeOutOfRange";
    case Status::kInvalidTransition: return "kInvalidTransition";
    case Status::kSensorNonFinite: return "kSensorNonFinite";
    case Status::kSensorJointOutOfRange: return "kSensorJointOutOfRange";
    case Status::kSensorVelocityTooHigh: return "kSensorVelocityTooHigh";
    case Status::kSensorTimeout: return "kSensorTimeout";
    case Status::kFaulted: return "kFaulted";
    case Status::kCnnSectionInvalid: return "kCnnSectionInvalid";
    case Status::kNoCnnPolicy: return "kNoCnnPolicy";
    case Status::kCnnInferenceFailed: return "kCnnInferenceFailed";
    case Status::kNonFiniteAction: return "kNonFiniteAction";
    case Status::kStatusCount: break;
  }
  return "kUnknownStatus";
}

}  // namespace gpsplace
