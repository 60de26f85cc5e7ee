// Silhouette extraction with OpenCV: plate difference, threshold, open/close, largest component, holes
// filled; plus the mesh silhouette rasteriser and mask IoU used for evaluation.
#include "fitting/photo/silhouette.h"

#include "fitting/photo/raster.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

namespace station::photo {
namespace {

cv::Mat wrap(const ImageRgb8& image) {
  return cv::Mat(image.height(), image.width(), CV_8UC3, const_cast<std::uint8_t*>(image.data()));
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

Result<ViewSilhouette> extractSilhouette(const PhotoView& view, const std::string& canonical, ViewKind kind,
                                         const PhotoOptions& options, std::vector<std::string>& warnings) {
  const std::string where = "photo view '" + view.name + "'";
  if (view.image.empty() || view.image.channels() != 3)
    return Error(ErrorCode::kInvalidArgument, where + ": the photo is empty or not RGB");
  if (view.plate.width() != view.image.width() || view.plate.height() != view.image.height() ||
      view.plate.channels() != 3) {
    return Error(ErrorCode::kInvalidArgument,
                 where +
                     ": the background plate is missing or not the photo's size: capture the empty booth "
                     "with the same camera");
  }
  if (Status s = view.camera.validate(); !s) return s.error().withContext(where);
  if (view.camera.width != view.image.width() || view.camera.height != view.image.height()) {
    return Error(ErrorCode::kInvalidArgument,
                 where + ": the camera calibration is " + std::to_string(view.camera.width) + "x" +
                     std::to_string(view.camera.height) + " but the photo is " +
                     std::to_string(view.image.width()) + "x" + std::to_string(view.image.height()));
  }
  const cv::Mat image = wrap(view.image);
  const cv::Mat plate = wrap(view.plate);
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_RGB2GRAY);
  const double brightness = cv::mean(grey)[0];
  if (brightness < options.minBrightness) {
    return Error(ErrorCode::kInvalidArgument, where + ": the photo is too dark (mean luminance " +
                                                  fmt(brightness) + " < " + fmt(options.minBrightness) +
                                                  "): check the booth lights and the camera exposure");
  }
  if (brightness < options.warnBrightness) {
    warnings.push_back(where + ": the photo is dim (mean luminance " + fmt(brightness) +
                       "); silhouettes may be less accurate");
  }
  cv::Mat diff;
  cv::absdiff(image, plate, diff);
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  cv::Mat maxDiff = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  cv::Mat mask;
  cv::threshold(maxDiff, mask, options.differenceThreshold, 255, cv::THRESH_BINARY);
  if (options.morphologyRadius > 0) {
    const int k = 2 * options.morphologyRadius + 1;
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  const double total = static_cast<double>(mask.rows) * mask.cols;
  int best = -1, second = -1;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (best < 0 || area > stats.at<int>(best, cv::CC_STAT_AREA)) {
      second = best;
      best = i;
    } else if (second < 0 || area > stats.at<int>(second, cv::CC_STAT_AREA)) {
      second = i;
    }
  }
  const double bestArea = best < 0 ? 0.0 : stats.at<int>(best, cv::CC_STAT_AREA);
  if (best < 0 || bestArea < options.minPersonFraction * total) {
    return Error(ErrorCode::kNotFound,
                 where + ": no person found (largest difference to the empty-booth plate covers " +
                     fmt(100.0 * bestArea / total) +
                     "% of the image): is the visitor in the booth, is the "
                     "plate from this camera?");
  }
  if (second >= 0) {
    const double secondArea = stats.at<int>(second, cv::CC_STAT_AREA);
    if (secondArea >= options.secondPersonRatio * bestArea &&
        secondArea >= options.minPersonFraction * total) {
      return Error(ErrorCode::kInvalidArgument,
                   where + ": two people or large objects in the booth (a second region of " +
                       fmt(100.0 * secondArea / total) + "% of the image): only the visitor may stand in it");
    }
  }
  const int bw = stats.at<int>(best, cv::CC_STAT_WIDTH), bh = stats.at<int>(best, cv::CC_STAT_HEIGHT);
  if (kind == ViewKind::kBody && (bh < 1.2 * bw && bh < 0.4 * mask.rows)) {
    warnings.push_back(where + ": the largest region is not person-shaped (" + std::to_string(bw) + "x" +
                       std::to_string(bh) + " px)");
  }
  cv::Mat person = (labels == best);
  // Fill holes: draw the outer contours filled.
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(person.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::Mat filled = cv::Mat::zeros(mask.size(), CV_8U);
  cv::drawContours(filled, contours, -1, cv::Scalar(255), cv::FILLED);
  const int top = stats.at<int>(best, cv::CC_STAT_TOP);
  const int bottom = top + bh - 1;
  if (top <= 0) {
    if (kind == ViewKind::kBody) {
      return Error(ErrorCode::kInvalidArgument,
                   where +
                       ": the head is cut off by the top of the frame: the visitor is too tall for the "
                       "camera framing or stands too close");
    }
    warnings.push_back(where + ": the head touches the top of the frame; the face fit uses what is visible");
  }
  if (kind == ViewKind::kBody && bottom >= mask.rows - 1) {
    return Error(ErrorCode::kInvalidArgument,
                 where + ": the feet are cut off by the bottom of the frame: check the camera framing");
  }
  // Confidence: how far above the threshold the difference is on the pixels just inside the outline.
  cv::Mat eroded;
  cv::erode(filled, eroded, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
  cv::Mat band = filled & ~eroded;
  cv::Mat clear;
  cv::threshold(maxDiff, clear, 2.0 * options.differenceThreshold, 255, cv::THRESH_BINARY);
  const double bandCount = cv::countNonZero(band);
  const double clearCount = cv::countNonZero(band & clear);
  ViewSilhouette out;
  out.view = canonical;
  out.confidence = bandCount > 0 ? clearCount / bandCount : 0.0;
  out.areaFraction = cv::countNonZero(filled) / total;
  out.mask = ImageGray8(mask.cols, mask.rows, 1, 0);
  std::copy(filled.datastart, filled.dataend, out.mask.data());
  if (out.confidence < 0.5)
    warnings.push_back(where + ": the visitor barely stands out from the backdrop (silhouette confidence " +
                       fmt(out.confidence) + "): clothing close to the backdrop colour?");
  return out;
}

ImageGray8 meshSilhouette(const Mesh& mesh, const CameraModel& camera) {
  // Pixels by their centres, as the photos are rendered (our pixel u covers [u, u+1)).
  std::vector<Eigen::Vector2d> pixel(mesh.positions.size(), Eigen::Vector2d::Zero());
  std::vector<std::uint8_t> valid(mesh.positions.size(), 0);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    if (auto p = camera.project(mesh.positions[i])) {
      pixel[i] = *p;
      valid[i] = 1;
    }
  }
  std::vector<std::uint8_t> cells;
  fillTriangles(pixel, valid, mesh.triangles, camera.width, camera.height, 255, cells);
  ImageGray8 out(camera.width, camera.height, 1, 0);
  std::copy(cells.begin(), cells.end(), out.data());
  return out;
}

double maskIoU(const ImageGray8& a, const ImageGray8& b) {
  if (a.width() != b.width() || a.height() != b.height()) return 0.0;
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool x = a.data()[i] != 0, y = b.data()[i] != 0;
    inter += (x && y);
    uni += (x || y);
  }
  return uni == 0 ? 0.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

}  // namespace station::photo
