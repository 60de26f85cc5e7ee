#pragma once
// fit.json: a FittedBody on disk (generic body version, rest positions and joint centres, capture pose,
// provenance, scan distances), so a session can be exported, re-exported or inspected from disk.

#include <filesystem>
#include <string>

#include "core/result.h"
#include "fitting/avatar/avatar.h"

namespace station::avatar {

// The JSON text of a fitted body (metres; quaternions as [w, x, y, z]).
std::string fittedToJson(const FittedBody& fitted);
// Parses fit.json and checks it against the structure (sizes, version); errors name the file and field.
Result<FittedBody> fittedFromJson(const std::string& text, const std::string& name,
                                  const body::GenericBody& body);

// Atomic write / read of fit.json.
Status writeFitted(const std::filesystem::path& path, const FittedBody& fitted);
Result<FittedBody> readFitted(const std::filesystem::path& path, const body::GenericBody& body);

}  // namespace station::avatar
