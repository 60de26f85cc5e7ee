#include "core/result.h"

#include <cstring>

namespace station {

const char* errorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid-argument";
    case ErrorCode::kNotFound:
      return "not-found";
    case ErrorCode::kIo:
      return "io";
    case ErrorCode::kParse:
      return "parse";
    case ErrorCode::kUnsupported:
      return "unsupported";
    case ErrorCode::kTimeout:
      return "timeout";
    case ErrorCode::kDisconnected:
      return "disconnected";
    case ErrorCode::kEndOfStream:
      return "end-of-stream";
    case ErrorCode::kCancelled:
      return "cancelled";
    case ErrorCode::kFailedPrecondition:
      return "failed-precondition";
    case ErrorCode::kInternal:
      return "internal";
  }
  return "unknown";
}

std::string Error::toString() const {
  if (sysErrno_ == 0) return message_;
  char buffer[256];
  // GNU strerror_r returns a pointer that may or may not be into buffer.
  const char* text = strerror_r(sysErrno_, buffer, sizeof buffer);
  return message_ + ": " + text;
}

Error Error::withContext(const std::string& context) const {
  return Error(code_, context + ": " + message_, sysErrno_);
}

}  // namespace station
