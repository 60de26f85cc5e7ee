#pragma once
// Preview pictures of a session for the report, all from our own Embree renderer (no GPU): turntable
// strips of a mesh, the avatar seen by a photo camera beside that photo, a scan-distance heat map, and
// feature points drawn over a photo.

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/render/render.h"
#include "core/result.h"

namespace station {

// One view of a turntable: the camera at `angleDeg` about the vertical, its key light turning with it so the
// back view is lit like the front one.
PreviewOptions turntableView(double angleDeg, int tileWidth, int tileHeight, double fovDeg);
// Front, side and back views of a mesh (textured when `texture` is given and the mesh has UVs).
Result<ImageRgb8> turntableStrip(const Mesh& mesh, int tileWidth, int tileHeight,
                                 const ImageRgb8* texture = nullptr);
// The mesh rendered by `camera` over `plate`, placed right of `photo`: a direct comparison. Both at `scale`
// times the camera's resolution (the photo and plate are resampled; the report shows them small).
Result<ImageRgb8> besidePhoto(const Mesh& mesh, const CameraModel& camera, const ImageRgb8& photo,
                              const ImageRgb8& plate, const ImageRgb8* texture = nullptr, double scale = 1.0);
// Per-vertex colours for |distance| (metres): blue 0, green half, red at `fullScale` and beyond; grey NaN.
std::vector<Rgb8> heatColours(const std::vector<float>& distances, double fullScale);
// A horizontal colour bar legend for heatColours, labelled by the caller.
ImageRgb8 heatLegend(int width, int height);
// Draws a marker (a ring and a centre dot) at each pixel position, in place.
void drawMarkers(ImageRgb8& image, const std::vector<Eigen::Vector2d>& pixels, const Rgb8& colour,
                 int radius);
// Concatenates images left to right (heights padded with white to the tallest).
ImageRgb8 sideBySide(const std::vector<const ImageRgb8*>& images);

}  // namespace station
