#pragma once
// Feature points of photo-cloning: named 2D points per view (pixels of that view's photo) with a
// confidence and where they came from, the posture read from them and the 3D skeleton. Stored as
// features.json; an operator may edit the points and re-run, and the edited points win.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"

namespace station::photo {

// Who placed a feature point.
enum class FeatureSource { kAuto, kOperator };
// "auto" or "operator".
const char* featureSourceName(FeatureSource source);

// One feature point in one view.
struct FeaturePoint {
  std::string name;                                 // e.g. "top_of_head", "l_armpit", "crotch", "nose_tip"
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // image position, pixels (x right, y down)
  double confidence = 0.0;                          // [0,1]; operator points have 1
  FeatureSource source = FeatureSource::kAuto;
};

// The feature points found in one view.
struct ViewFeatures {
  std::string view;                  // canonical view name: front, back, left, right, face_front, face_side
  std::vector<FeaturePoint> points;  // unique names
  // The point with this name, or nullptr.
  const FeaturePoint* find(const std::string& name) const;
  // Sets (adds or replaces) a point.
  void set(const FeaturePoint& point);
};

// One 3D skeleton point (joint centre in the capture pose, world frame, metres).
struct SkeletonPoint {
  std::string name;  // H-Anim joint name (l_shoulder, ...)
  Vec3 position = Vec3::Zero();
};

// The visitor's posture read from the photos (degrees, left/right are the visitor's).
struct Posture {
  double lShoulderAbductionDeg = 0, rShoulderAbductionDeg = 0;  // arm away from the body, in the front plane
  double lElbowFlexionDeg = 0, rElbowFlexionDeg = 0;            // forearm forward from the upper arm
  double lHipAbductionDeg = 0, rHipAbductionDeg = 0;            // leg away from the body, front plane
  double lElbowOutwardDeg = 0, rElbowOutwardDeg = 0;  // forearm turned away from the body at the elbow
  // Upper arm swung forward at the shoulder in the side plane, from the generic rest pose's direction (whose
  // upper arm leans back); set so that the upper arm hangs in the front plane through the shoulder.
  double lShoulderFlexionDeg = 0, rShoulderFlexionDeg = 0;
};

// Everything photo-cloning found.
struct Features {
  std::vector<ViewFeatures> views;
  std::vector<SkeletonPoint> skeleton;  // joint centres, capture pose (output only; ignored on input)
  Posture posture;                      // output only; ignored on input
  // The features of a view, or nullptr.
  const ViewFeatures* find(const std::string& view) const;
  ViewFeatures* find(const std::string& view);
  // The features of a view, created empty when absent.
  ViewFeatures& view(const std::string& view);
};

// features.json text (pretty, stable order): views -> points {x, y, confidence, source}, skeleton, posture.
std::string featuresToJson(const Features& features);
// Parses features.json; fileName is used in messages. Points without "source" count as operator points
// (an operator typed them); errors name the file, the view and the point that is malformed.
Result<Features> featuresFromJson(const std::string& text, const std::string& fileName);

}  // namespace station::photo
