#pragma once
// Feature detection on silhouettes resampled onto a world plane through the visitor (front/back views:
// the plane z = offset, horizontal coordinate h = world x; side views: the plane x = offset, h = world z).
// Working in world units makes the rules independent of the camera and lets the same detector run on
// the photo and on the posed generic body, so the two sets of features correspond point by point.

#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/mesh.h"

namespace station::photo {

// A mask on a world plane; row 0 is the lowest y.
struct PlaneMask {
  int axis = 0;           // 0: h = world x (plane z = offset); 2: h = world z (plane x = offset)
  double offset = 0.0;    // plane position along the other horizontal axis, metres
  double h0 = 0, y0 = 0;  // lower-left corner of cell (0, 0), metres
  double step = 0.004;    // cell size, metres
  int cols = 0, rows = 0;
  std::vector<std::uint8_t> cells;  // row-major, 1 = inside
  bool at(int c, int r) const { return c >= 0 && r >= 0 && c < cols && r < rows && cells[r * cols + c]; }
  double hOf(int c) const { return h0 + (c + 0.5) * step; }
  double yOf(int r) const { return y0 + (r + 0.5) * step; }
  int colOf(double h) const;
  int rowOf(double y) const;
  Eigen::Vector3d world(double h, double y) const;
};

// Samples a full-resolution mask at the projections of the cells of a plane region.
PlaneMask resampleMask(const ImageGray8& mask, const CameraModel& camera, int axis, double offset,
                       double hMin, double hMax, double yMin, double yMax, double step);

// The mesh's silhouette as a camera at `eye` sees it, straight on a plane region (same grid as
// resampleMask): every vertex is moved along its ray from the eye onto the plane and the triangles are
// filled. Equals resampleMask of the mesh's rendered silhouette without rendering the image.
PlaneMask meshOnPlane(const Mesh& mesh, const Eigen::Vector3d& eye, int axis, double offset, double hMin,
                      double hMax, double yMin, double yMax, double step);

// The plane region features are detected on: front/back views the plane z = 0 (x in [-1.2, 1.2] m), side
// views the plane x = 0 (z in [-0.8, 0.8] m), y in [-0.15, 2.3] m (the toes reach below the floor line); from
// a view's silhouette image ...
PlaneMask viewPlane(const ImageGray8& mask, const CameraModel& camera, bool side, double step);
// ... or from a mesh seen by the view's camera (no image rendered).
PlaneMask viewPlaneOfMesh(const Mesh& mesh, const CameraModel& camera, bool side, double step);
// The grid phase of mask i of viewPlanesOfMesh: (h, y) offsets in cells, each in (0, 1).
Eigen::Vector2d gridPhase(int i, int phases);
// The mesh as viewPlaneOfMesh sees it on `phases` (2, 4 or 8) grids moved by sub-cell offsets: mask i's
// grid lies gridPhase(i, phases) cells lower in h and y than viewPlane's (same cell, same region size). The
// phases form a rank-1 lattice, so along each axis they are evenly spaced 1 / phases apart. Cells are set by
// their centres (the renderers' convention, as resampleMask samples a photo), from one raster of cell
// step / phases whose cell centres are those of every phase's grids.
std::vector<PlaneMask> viewPlanesOfMesh(const Mesh& mesh, const CameraModel& camera, bool side, double step,
                                        int phases);

// A feature on the plane: (h, y) in metres.
struct PlaneFeature {
  std::string name;
  Eigen::Vector2d hy = Eigen::Vector2d::Zero();
  double confidence = 0.0;
};

// Front/back silhouette features: top_of_head, neck_l/neck_r, l_/r_acromion, l_/r_armpit, l_/r_elbow,
// l_/r_wrist, l_/r_wrist_centroid (the
// wrist band's centroid, weighted towards its narrowest samples), l_/r_fingertip, l_/r_arm_axis_top/_bottom
// (ends of the arm's centreline fit), l_/r_arm_edge_top/_bottom and l_/r_forearm_edge_top/_bottom (line fits
// of the upper arm's and forearm's outer silhouette edge, found also when the arm touches the torso),
// waist_l/waist_r, hip_l/hip_r, crotch, l_/r_thigh, l_/r_knee, l_/r_ankle, sole. l_ is the visitor's left
// (+x). Empty when the mask is empty.
std::vector<PlaneFeature> detectFrontFeatures(const PlaneMask& mask);
// Side silhouette features (h = z, front is +z): top_of_head, neck_front/neck_back, chin, nose_tip, chest,
// back, belly, buttock, heel, toe_tip, hand_front (most forward point at the hands' height). Heights of the
// front features guide the search bands.
std::vector<PlaneFeature> detectSideFeatures(const PlaneMask& mask, const std::vector<PlaneFeature>& front);
// Face profile features on the face_side view (h = z): forehead, nose_tip, lips, chin, neck_front,
// top_of_head (middle of the top row) and back_of_head (rearmost point from the nose's height up).
std::vector<PlaneFeature> detectProfileFeatures(const PlaneMask& mask, double neckY);

// The feature with this name, or nullptr.
const PlaneFeature* findFeature(const std::vector<PlaneFeature>& features, const std::string& name);

}  // namespace station::photo
