#include "station/viewer.h"

#include <cstdlib>

#include "core/fs.h"
#include "station/report.h"

#ifndef STATION_XITE_DIR
#define STATION_XITE_DIR ""
#endif

namespace station {

std::string xiteDir() {
  if (const char* env = std::getenv("STATION_XITE_DIR"); env && *env) return env;
  return STATION_XITE_DIR;
}

namespace {

// Text that is safe inside a <script> element.
std::string scriptSafe(std::string text) {
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3))
    text.replace(at, 2, "<\\/");
  return text;
}

}  // namespace

Result<std::string> embeddedViewer(const exporter::AvatarExport& avatar, const std::filesystem::path& texturePng) {
  const std::filesystem::path dir = xiteDir();
  auto core = readFile(dir / "x_ite.min.js");
  auto hanim = readFile(dir / "assets" / "components" / "HAnimComponent.min.js");
  auto css = readFile(dir / "x_ite.css");
  if (!core || !hanim || !css) {
    return Error(ErrorCode::kNotFound, "3D viewer left out: X_ITE is not installed in " + dir.string() +
                                           " (run `make deps`, or set STATION_XITE_DIR to X_ITE's dist folder)");
  }
  exporter::SceneExportOptions options;
  if (avatar.texture) {
    STATION_ASSIGN_OR_RETURN(const std::string png, readFile(texturePng));
    options.textureUrl = "data:image/png;base64," + base64(png);
  }
  STATION_ASSIGN_OR_RETURN(const std::string x3d, exporter::encodeX3d(avatar, options));
  return "<style>" + *css + "</style><script>" + scriptSafe(*core) + "</script><script>" + scriptSafe(*hanim) +
         "</script><script type=\"model/x3d+xml\" id=\"avatar-x3d\">" + scriptSafe(x3d) +
         "</script><x3d-canvas id=\"avatar-canvas\" splashScreen=\"false\" contextMenu=\"false\"></x3d-canvas>"
         "<p id=\"viewer-state\">loading the avatar…</p><script>(async () => {"
         "const state = document.getElementById('viewer-state');"
         "try { const browser = X3D.getBrowser(document.getElementById('avatar-canvas'));"
         "const scene = await browser.createX3DFromString(document.getElementById('avatar-x3d').textContent);"
         "await browser.replaceWorld(scene); state.textContent = 'the avatar plays its motion (drag to turn)';"
         "state.dataset.loaded = 'true'; } catch (e) { state.textContent = 'viewer error: ' + e; }"
         "})();</script>";
}

std::string standaloneViewerPage(const std::string& fragment) {
  return "<!DOCTYPE html><html><head><meta charset=utf-8><title>avatar</title><style>body{margin:0}"
         "x3d-canvas{width:100vw;height:92vh;display:block}</style></head><body>" +
         fragment + "</body></html>\n";
}

}  // namespace station
