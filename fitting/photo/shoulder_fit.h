#pragma once
// Shoulder tops from the front silhouette. The contours of the torso are horizontal rings fitted across
// (their width), so nothing set the height of the shoulder's top between the neck and the acromion: the
// generic body's slope stayed (on MakeHuman's base 18 mm too high by the neck, 17 mm too low by the
// acromion), and the booth's range heads, all looking across, see no shoulder top either: the avatar kept
// it. In the front view that top is the silhouette's upper edge; this moves the skin near it up or down
// onto that edge.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fitting/photo/shape_fit.h"

namespace station::photo {

struct ShoulderFitReport {
  std::array<int, 2> columns{0, 0};         // columns of the front view fitted (left, right shoulder)
  std::array<double, 2> maxMove{0.0, 0.0};  // largest vertical move (m) of a vertex, per shoulder
};

// Moves the capture positions of the `movable` vertices vertically so the shoulder's top, in the front view
// between the neck (|x| = neckX[s]; s = 0 the visitor's left, +x) and the acromion (|x| = acromionX[s]),
// meets the silhouette's upper edge. Per 5 mm column of x, the skin's section by the plane x = column under
// `ceiling[s]` (the neck feature's height: the neck and head stand above) gives the point highest in the
// image; the shoulder starts at the first column, out from the neck, where that top falls less steeply than
// 45 degrees. Each column's top moves onto the edge (a march along the image's vertical, at most 4 cm either
// way), the moves smoothed along the shoulder; a vertex takes its column's move fully at the top, fading to
// none 7 cm below it, and the move fades in over 1.5 cm from the shoulder's start and out over 2 cm past the
// acromion. A triangle of `triangles` (the skin's) the moves would turn by more than 60 degrees has its
// corners' moves halved until none does (at most six times, then dropped). Two passes.
ShoulderFitReport fitShoulderTops(const FitView& front, std::span<const Tri> triangles,
                                  const std::vector<std::uint8_t>& movable,
                                  const std::array<double, 2>& neckX, const std::array<double, 2>& ceiling,
                                  const std::array<double, 2>& acromionX, std::vector<Vec3>& capture);

}  // namespace station::photo
