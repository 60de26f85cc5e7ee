#pragma once
// Helpers shared by the commands that work on stored sessions.

#include <string>

#include "acquisition/store/session_store.h"
#include "core/result.h"

namespace station {

// Opens the sessions folder given with --sessions, or "sessions" when none was given.
Result<acquisition::SessionStore> openSessionStore(const std::string& sessionsOption);

}  // namespace station
