#pragma once
// Private to fitting/export: the texture atlas as a PNG file beside a scene, or as PNG bytes for the glb.

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/image.h"
#include "core/result.h"

namespace station::exporter::detail {

// "<stem>.png" of a scene file path, e.g. "avatar.png" for ".../avatar.x3d".
std::string textureFileName(const std::filesystem::path& scenePath);
// Writes the texture as PNG at scenePath's folder / url (url relative, no "..").
Status writeTextureBeside(const std::filesystem::path& scenePath, const std::string& url,
                          const Image<std::uint8_t>& texture);
// PNG bytes of an RGB or RGBA image (lossless).
Result<std::string> encodePngBytes(const Image<std::uint8_t>& image);

}  // namespace station::exporter::detail
