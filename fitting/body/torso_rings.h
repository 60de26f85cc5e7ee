#pragma once
// The torso's horizontal rings from the waist to the chest, and moving one of them to a given height along
// the skin: the rings lie 2-2.5 cm apart, and a feature between two of them (the bust points) is cut flat by
// the triangles between the rings. Used by photo-cloning (the side photo's chest) and refinement (the
// scan's).

#include <cstdint>
#include <vector>

#include "fitting/body/generic_body.h"

namespace station::body {

// The 48-point rings (contours) of the l1, t10 and t6 segments, bottom to top, each once (a segment's first
// contour is the one below's last). Empty when the body has another layout.
std::vector<const std::vector<std::uint32_t>*> torsoRings(const GenericBody& body);

// What slideRingToHeight did.
struct RingSlide {
  int ring = -1;     // index in torsoRings (0 = the lowest), -1: nothing moved
  double moved = 0;  // how far the ring's mean height moved (m, + up)
};
// Moves the torso ring whose mean height in `positions` is nearest `height` (the lowest and the highest ring
// stay: they hold the waist's and the yoke's shape) towards it: each vertex slides along its column's edge
// towards the ring above or below, at most 45 % of the way, so the skin keeps its surface and only where it
// is sampled changes. Nothing moves when the nearest ring lies within 1 mm, or `height` is not finite.
RingSlide slideRingToHeight(const GenericBody& body, double height, std::vector<Vec3>& positions);

}  // namespace station::body
