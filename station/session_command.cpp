#include "station/session_command.h"

namespace station {

Result<acquisition::SessionStore> openSessionStore(const std::string& sessionsOption) {
  return acquisition::SessionStore::open(sessionsOption.empty() ? std::string("sessions") : sessionsOption);
}

}  // namespace station
