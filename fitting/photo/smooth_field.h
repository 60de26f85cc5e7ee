#pragma once
// A smooth scalar field in 3D interpolating values at scattered centres: the polyharmonic (biharmonic in
// 3D) spline f(p) = sum_i w_i * -|p - c_i| + a . (1, p), the function of least bending energy through the
// values, with an affine part (so a pure scale or shift is reproduced exactly) and optional per-centre
// smoothing (a value with smoothing > 0 is approximated, not matched). Used by the head fit to spread
// feature and silhouette displacements over the head.

#include <span>

#include <Eigen/Core>

#include "core/mesh.h"
#include "core/result.h"

namespace station::photo {

// The fitted field; default-constructed it is zero everywhere.
class SmoothField {
 public:
  // Fits the field through (centres[i], values[i]); smoothing[i] >= 0 (metres, the kernel's unit; 0 = exact).
  // Errors: sizes differ, no centre, or the system cannot be solved (a non-finite solution).
  static Result<SmoothField> fit(std::span<const Vec3> centres, std::span<const double> values,
                                 std::span<const double> smoothing);
  // The field's value at p.
  double operator()(const Vec3& p) const;

 private:
  std::vector<Vec3> centres_;
  Eigen::VectorXd weights_;
  Eigen::Vector4d affine_ = Eigen::Vector4d::Zero();
};

}  // namespace station::photo
