#pragma once
// Exit codes of the `station` program (documented in the README).

#include "core/result.h"

namespace station {

inline constexpr int kExitOk = 0;        // success
inline constexpr int kExitFailure = 1;   // the work failed (I/O error, internal error, fit failed)
inline constexpr int kExitUsage = 2;     // bad command line (unknown option, missing argument)
inline constexpr int kExitBadInput = 3;  // bad input data: unreadable file, invalid config, not a person
inline constexpr int kExitNotFound = 4;  // a named file, session or device does not exist
inline constexpr int kExitDevice = 5;    // a device failed (timeout, disconnect)

// The exit code that reports an error of this kind.
int exitCodeFor(const Error& error);

}  // namespace station
