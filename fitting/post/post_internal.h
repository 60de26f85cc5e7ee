#pragma once
// Steps of post-processing shared between its source files (not part of the public API).

#include <vector>

#include "fitting/post/post.h"
#include "fitting/refine/scan_index.h"

namespace station::post::detail {

// Vertex normals of the generic body's skin at `positions`.
std::vector<Vec3f> skinNormals(const body::GenericBody& generic, const std::vector<Vec3>& positions);

// Best-fit plane of points: centroid and unit normal (smallest principal axis).
void fitPlane(std::span<const Vec3> points, Vec3& centroid, Vec3& normal);

// Reorders the positions of crossing contours (angle order about the centroid, counter-clockwise about the
// stack direction, starting at the first point). Updates the report's crossing/reorder counts.
void reorderContours(const body::GenericBody& generic, std::vector<Vec3>& positions, PostReport& report);

// Projects scan-provenance contour points onto their contour plane, then along the normal onto the scan;
// a vertex whose re-projection is refused goes back where it was.
Status projectContours(const body::GenericBody& generic, const refine::ScanIndex& scan,
                       const PostOptions& options, const std::vector<avatar::Provenance>& provenance,
                       std::vector<Vec3>& positions, PostReport& report);

// Facets straddling the scan: a skin whose vertices lie on the scan has its flat triangles inside a convex
// surface (a calf's 28-point rings: 0.2-0.4 mm, a girth 1.5-2.5 mm short). Every scan-provenance vertex on
// smooth skin (each of its all-scan triangles within 30 degrees of its normal) of whose triangles at least
// half have every corner on the scan and find it within reach along their normals moves along its own normal
// by 3/4 of the mean centroid-to-scan distance of those triangles (the mean of a quadratic's linear
// interpolation error over a triangle), at most options.straddleMaxOffset; its triangles then lie on the
// scan on average (the least-squares position of a piecewise-flat skin). Counts in the report.
void straddleScan(const body::GenericBody& generic, const refine::ScanIndex& scan, const PostOptions& options,
                  const std::vector<avatar::Provenance>& provenance, std::vector<Vec3>& positions,
                  PostReport& report);

// The crotch onto the scan's (fitting/post/crotch.cpp): where the avatar's saddle between the thighs
// (measure::crotchSaddle, searched from the capture hip joints' midpoint) lies above the scan's (the same
// search by rays cast up through the scan) by 1 mm to options.crotchMaxLowering, or below it by 1 mm to
// options.crotchMaxRaising, the skin around it (3 cm across, 4.5 cm along the body, up to 3 cm above it; none
// below it) moves by that gap, faded; three passes. postProcess runs it last, after the untangling, and keeps
// it only if no default-pose triangle turns over. Heights and the gaps before and after in the report.
void crotchOntoScan(const body::GenericBody& generic, const refine::ScanIndex& scan,
                    const PostOptions& options, const avatar::FittedBody& fitted,
                    std::vector<Vec3>& positions, PostReport& report);

// Each arm's elbow ring slides along the arm onto its bend, the elbow landmark of fitting/measure (the upper
// arm's and forearm's axes' closest approach on the skin), when that lies 5 mm to 8 cm along the arm from the
// ring: photo-cloning places the elbow by one scale for the whole arm, and on the MakeHuman bodies the scan's
// bend lay 2.5-7.5 cm nearer the shoulder than the photo clone's ring (whose centre post then makes the elbow
// joint, so the avatar bent its arm below the visitor's elbow). The rest shape follows the capture skin.
Status elbowRingsOntoBend(const body::GenericBody& generic, avatar::FittedBody& fitted, PostReport& report);
// Moves side's ("l" or "r") elbow ring `delta` metres along the arm (+ towards the wrist) in `positions`: the
// rings between the armpit's second ring and the wrist's are spread again, the upper arm's evenly over the
// new upper arm and the forearm's over the forearm, each vertex along its column of rings, so the arm's
// surface stays and only where its rings lie changes. False (nothing moved) when the elbow would come within
// 2 cm of those end rings or the arm has another layout.
bool slideElbowRing(const body::GenericBody& generic, const std::string& side, double delta,
                    std::vector<Vec3>& positions);

// Hermite spline over each shoulder top (mid-shoulder -> end-shoulder, tangent towards the second contour
// of the upper arm); vertices farther than the tolerance from it move onto it, except those projection landed
// on the scan (provenance scan: the range surface is the visitor's, the spline only stands in for it).
void shoulderSpline(const body::GenericBody& generic, const PostOptions& options,
                    const std::vector<avatar::Provenance>& provenance, std::vector<Vec3>& positions,
                    PostReport& report);

// Crowded skin: triangles fitting squeezed to slivers (under options.crowdedAltitude high where the generic
// body's are more than twice that; vertices that landed close together on the scan) fold as soon as the body
// bends (the salsa's neck and shoulders). Their corners and the corners' neighbours slide along the skin
// towards their neighbours' centroid (ten steps of half the tangential part of the umbrella vector, each
// ending on the skin as it was: its closest point): the triangles even out while the surface stays. Moves
// that turn a default-pose triangle over are put back. Counts in the report.
Status relaxCrowding(const body::GenericBody& generic, const PostOptions& options,
                     const avatar::FittedBody& fitted, std::vector<Vec3>& positions, PostReport& report);

// Lifts every position below options.floorHeight onto it (a flat sole where the foot stands) and counts them.
void liftOntoFloor(const PostOptions& options, std::vector<Vec3>& positions, PostReport& report);

// Straightens triangles of the default-pose skin `rest` turned over against the generic body's: the skin's
// offset from the generic body is smoothed in growing rings around them. Counts in the report (and a
// warning if any stay turned).
void untangleRest(const body::GenericBody& generic, std::vector<Vec3>& rest, PostReport& report);

// Straightens triangles the avatar folds (and the generic body does not) while playing the built-in walk: the
// offset from the generic body is smoothed in growing rings around them. The default pose stays fold-free.
Status untangleInMotion(const body::GenericBody& generic, avatar::FittedBody& fitted, PostReport& report);

}  // namespace station::post::detail
