#pragma once
// The 3D viewer of the report: X_ITE (npm, installed by `make deps`) inlined into the page with its HAnim
// component, and the avatar's X3D (texture as a data URL) loaded from a string, so report.html works from
// file:// with no server and no network.

#include <filesystem>
#include <string>

#include "core/result.h"
#include "fitting/export/export.h"

namespace station {

// Folder holding x_ite.min.js, x_ite.css and assets/components/HAnimComponent.min.js: $STATION_XITE_DIR, or
// the npm folder of this source tree (tests/viewers/node_modules/x_ite/dist).
std::string xiteDir();

// An HTML fragment (scripts + <x3d-canvas>) that shows and animates the avatar; texturePng (may not exist)
// is inlined as the texture. Error (with what to do) when X_ITE is not installed.
Result<std::string> embeddedViewer(const exporter::AvatarExport& avatar,
                                   const std::filesystem::path& texturePng);

// A whole page around an embedded viewer fragment (viewer.html: just the avatar, self-contained too).
std::string standaloneViewerPage(const std::string& fragment);

}  // namespace station
