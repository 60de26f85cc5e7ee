#pragma once
// Synthetic scenes for the fusion tests: meshes rendered by core/render into millimetre depth views.

#include <memory>
#include <vector>

#include "acquisition/fusion/fusion.h"
#include "core/mesh.h"

namespace station::acquisition::testing {

// A UV sphere (outward, counter-clockwise) of the given radius and centre.
Mesh makeSphere(const Vec3& centre, double radius, int rings = 48, int segments = 96);

// Depth frames of a mesh from cameras at `eyes` looking at `target`, with the views pointing at them.
struct RenderedViews {
  std::vector<DepthImage> images;
  std::vector<DepthView> views;
};
// Renders the mesh from every eye (320x240, 58 degrees) into uint16 millimetre depth.
std::unique_ptr<RenderedViews> renderViews(const Mesh& mesh, const std::vector<Vec3>& eyes,
                                           const Vec3& target);

// Eyes on a horizontal ring of `count` cameras around `target` at `radius`, first one at +Z.
std::vector<Vec3> ringEyes(const Vec3& target, double radius, int count);

// Distance of every vertex from the sphere surface: mean and max.
struct SphereError {
  double mean = 0;
  double max = 0;
};
SphereError sphereError(const Mesh& mesh, const Vec3& centre, double radius);

}  // namespace station::acquisition::testing
