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

Result<std::string> embeddedViewer(const exporter::AvatarExport& avatar,
                                   const std::filesystem::path& texturePng) {
  const std::filesystem::path dir = xiteDir();
  auto core = readFile(dir / "x_ite.min.js");
  auto hanim = readFile(dir / "assets" / "components" / "HAnimComponent.min.js");
  auto css = readFile(dir / "x_ite.css");
  if (!core || !hanim || !css) {
    return Error(ErrorCode::kNotFound,
                 "3D viewer left out: X_ITE is not installed in " + dir.string() +
                     " (run `make deps`, or set STATION_XITE_DIR to X_ITE's dist folder)");
  }
  exporter::SceneExportOptions options;
  if (avatar.texture) {
    STATION_ASSIGN_OR_RETURN(const std::string png, readFile(texturePng));
    options.textureUrl = "data:image/png;base64," + base64(png);
  }
  STATION_ASSIGN_OR_RETURN(const std::string x3d, exporter::encodeX3d(avatar, options));
  // X_ITE finds its files relative to document.currentScript.src, which is empty for an inline script, and
  // loads its components with import(): point it at the page while it starts, map every component the
  // avatar's Immersive profile needs to an inlined data: module with an import map, and hand it its style
  // sheet as a data URL (the canvas only shows once x_ite.css has loaded; its decorative images are dropped).
  std::string style = *css;
  for (std::size_t at = style.find("url("); at != std::string::npos; at = style.find("url(", at + 4)) {
    const std::size_t close = style.find(')', at);
    if (close == std::string::npos) break;
    style.replace(at, close - at + 1, "url(data:,)");
  }
  std::string imports;
  for (const char* name : {"EventUtilities", "Geometry2D", "KeyDeviceSensor", "Scripting", "Text", "HAnim"}) {
    auto module = readFile(dir / "assets" / "components" / (std::string(name) + "Component.min.js"));
    if (!module) continue;
    imports += "['" + std::string(name) + "', 'data:text/javascript;base64," + base64(*module) + "'],";
  }
  // X_ITE fetches a tangent generator (WebAssembly) for lit meshes: served from the page too.
  std::string wasmUrl;
  if (auto wasm = readFile(dir / "assets" / "lib" / "mikktspace_bg.wasm"))
    wasmUrl = "data:application/wasm;base64," + base64(*wasm);
  const std::string shim =
      "<script>Object.defineProperty(document, 'currentScript', {configurable: true, get: () => ({src: "
      "document.location.href})});(() => {const set = Element.prototype.setAttribute;"
      "Element.prototype.setAttribute = function (name, value) {"
      "if (name === 'integrity' && this.tagName === 'LINK') return;"
      "if (name === 'href' && String(value).endsWith('/x_ite.css')) value = 'data:text/css;base64," +
      base64(style) +
      "';return set.call(this, name, value); };"
      "const map = {imports: {}};for (const [name, url] of [" +
      imports +
      "]) {"
      "for (const suffix of ['.js', '.min.js']) map.imports[new URL('assets/components/' + name + "
      "'Component' + "
      "suffix, document.location.href).href] = url; }"
      "const s = document.createElement('script'); s.type = 'importmap'; s.textContent = JSON.stringify(map);"
      "document.head.appendChild(s);const wasm = '" +
      wasmUrl +
      "';const fetch = window.fetch;"
      "window.fetch = (input, init) => wasm && String(input?.url ?? input).endsWith('/mikktspace_bg.wasm') ? "
      "fetch(wasm, init) : fetch(input, init);})();</script>";
  return shim + "<script>" + scriptSafe(*core) +
         "</script><script>delete document.currentScript;</script><script type=\"text/plain\" "
         "id=\"avatar-x3d\">" +
         base64(x3d) +
         "</script><x3d-canvas id=\"avatar-canvas\" splashScreen=\"false\" "
         "contextMenu=\"false\"></x3d-canvas>"
         "<p id=\"viewer-state\">loading the avatar…</p><script>(async () => {"
         "const state = document.getElementById('viewer-state');"
         "try { const browser = X3D.getBrowser(document.getElementById('avatar-canvas'));"
         "const bytes = Uint8Array.from(atob(document.getElementById('avatar-x3d').textContent), (c) => "
         "c.charCodeAt(0));"
         "const scene = await browser.createX3DFromString(new TextDecoder().decode(bytes));"
         "await browser.replaceWorld(scene); state.textContent = 'the avatar plays its motion (drag to "
         "turn)';"
         "state.dataset.loaded = 'true'; } catch (e) { state.textContent = 'viewer error: ' + e; }"
         "})();</script>";
}

std::string standaloneViewerPage(const std::string& fragment) {
  return "<!DOCTYPE html><html><head><meta charset=utf-8><title>avatar</title><style>body{margin:0}"
         "x3d-canvas{width:100vw;height:92vh;display:block}</style></head><body>" +
         fragment + "</body></html>\n";
}

}  // namespace station
