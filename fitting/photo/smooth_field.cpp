// Polyharmonic spline with an affine part: one dense (n + 4) system, solved by column-pivoting QR (the
// affine block is singular when the centres are coplanar; QR still gives a finite solution).
#include "fitting/photo/smooth_field.h"

#include <Eigen/QR>
#include <cmath>

namespace station::photo {

Result<SmoothField> SmoothField::fit(std::span<const Vec3> centres, std::span<const double> values,
                                     std::span<const double> smoothing) {
  const std::size_t n = centres.size();
  if (n == 0 || values.size() != n || smoothing.size() != n)
    return Error(ErrorCode::kInvalidArgument, "smooth field: need as many values and smoothings as centres");
  const Eigen::Index m = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m + 4, m + 4);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m + 4);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < i; ++j)
      a(i, j) = a(j, i) = -(centres[i] - centres[j]).norm();
    a(i, i) = std::max(0.0, smoothing[i]);
    a(i, m) = a(m, i) = 1.0;
    for (int k = 0; k < 3; ++k)
      a(i, m + 1 + k) = a(m + 1 + k, i) = centres[i][k];
    b(i) = values[i];
  }
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
  if (!x.allFinite())
    return Error(ErrorCode::kInternal, "smooth field: the interpolation system has no finite solution");
  SmoothField f;
  f.centres_.assign(centres.begin(), centres.end());
  f.weights_ = x.head(m);
  f.affine_ = x.tail(4);
  return f;
}

double SmoothField::operator()(const Vec3& p) const {
  double v = affine_(0) + affine_(1) * p.x() + affine_(2) * p.y() + affine_(3) * p.z();
  for (std::size_t i = 0; i < centres_.size(); ++i)
    v -= weights_(static_cast<Eigen::Index>(i)) * (p - centres_[i]).norm();
  return v;
}

}  // namespace station::photo
