#include "station/exit_codes.h"

namespace station {

int exitCodeFor(const Error& error) {
  switch (error.code()) {
    case ErrorCode::kInvalidArgument:
    case ErrorCode::kParse:
      return kExitBadInput;
    case ErrorCode::kNotFound:
      return kExitNotFound;
    case ErrorCode::kTimeout:
    case ErrorCode::kDisconnected:
      return kExitDevice;
    default:
      return kExitFailure;
  }
}

}  // namespace station
