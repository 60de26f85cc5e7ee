#include "core/image.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/fs.h"

namespace station {
namespace {

template <class T>
cv::Mat wrap(const Image<T>& image, int depth) {
  return cv::Mat(image.height(), image.width(), CV_MAKETYPE(depth, image.channels()),
                 const_cast<T*>(image.data()));
}

Status encodeAndWrite(const std::filesystem::path& path, const cv::Mat& mat) {
  std::vector<std::uint8_t> bytes;
  try {
    if (!cv::imencode(".png", mat, bytes)) {
      return Error(ErrorCode::kInternal, "could not encode PNG for " + path.string());
    }
  } catch (const cv::Exception& e) {
    return Error(ErrorCode::kInternal, "could not encode PNG for " + path.string() + ": " + e.what());
  }
  return writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Result<cv::Mat> decode(const std::filesystem::path& path, int flags) {
  auto bytes = readFile(path);
  if (!bytes) return bytes.error();
  cv::Mat raw(1, static_cast<int>(bytes->size()), CV_8UC1, bytes->data());
  cv::Mat mat;
  try {
    mat = cv::imdecode(raw, flags);
  } catch (const cv::Exception& e) {
    return Error(ErrorCode::kParse, path.string() + ": not a readable image: " + e.what());
  }
  if (mat.empty()) {
    return Error(ErrorCode::kParse,
                 path.string() + ": not a readable PNG/JPEG image (corrupt or truncated?)");
  }
  return mat;
}

}  // namespace

Status writePng(const std::filesystem::path& path, const Image<std::uint8_t>& image) {
  if (image.empty() || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
    return Error(ErrorCode::kInvalidArgument, "writePng " + path.string() + ": image is empty or has " +
                                                  std::to_string(image.channels()) + " channels");
  }
  cv::Mat mat = wrap(image, CV_8U);
  cv::Mat bgr;
  if (image.channels() == 3)
    cv::cvtColor(mat, bgr, cv::COLOR_RGB2BGR);
  else if (image.channels() == 4)
    cv::cvtColor(mat, bgr, cv::COLOR_RGBA2BGRA);
  else
    bgr = mat;
  return encodeAndWrite(path, bgr);
}

Image<std::uint8_t> resizeImage(const Image<std::uint8_t>& image, int width, int height) {
  Image<std::uint8_t> out(std::max(1, width), std::max(1, height), image.channels());
  if (image.empty()) return out;
  cv::Mat dst = wrap(out, CV_8U);
  const bool shrink = out.width() < image.width() && out.height() < image.height();
  cv::resize(wrap(image, CV_8U), dst, dst.size(), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

Status writePng16(const std::filesystem::path& path, const Image<std::uint16_t>& image) {
  if (image.empty() || image.channels() != 1) {
    return Error(ErrorCode::kInvalidArgument, "writePng16 " + path.string() + ": need one channel");
  }
  return encodeAndWrite(path, wrap(image, CV_16U));
}

Result<Image<std::uint8_t>> readImage8(const std::filesystem::path& path, bool keepGrey) {
  auto mat = decode(path, cv::IMREAD_UNCHANGED);
  if (!mat) return mat.error();
  cv::Mat m = *mat;
  if (m.depth() != CV_8U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  cv::Mat out;
  if (m.channels() == 1 && keepGrey)
    out = m;
  else if (m.channels() == 1)
    cv::cvtColor(m, out, cv::COLOR_GRAY2RGB);
  else if (m.channels() == 4)
    cv::cvtColor(m, out, cv::COLOR_BGRA2RGB);
  else
    cv::cvtColor(m, out, cv::COLOR_BGR2RGB);
  Image<std::uint8_t> image(out.cols, out.rows, out.channels());
  for (int y = 0; y < out.rows; ++y) {
    std::copy_n(out.ptr<std::uint8_t>(y), static_cast<std::size_t>(out.cols) * out.channels(), image.row(y));
  }
  return image;
}

Result<Image<std::uint16_t>> readPng16(const std::filesystem::path& path) {
  auto mat = decode(path, cv::IMREAD_UNCHANGED);
  if (!mat) return mat.error();
  if (mat->depth() != CV_16U || mat->channels() != 1) {
    return Error(ErrorCode::kParse, path.string() + ": expected a 16-bit single-channel PNG");
  }
  Image<std::uint16_t> image(mat->cols, mat->rows, 1);
  for (int y = 0; y < mat->rows; ++y)
    std::copy_n(mat->ptr<std::uint16_t>(y), mat->cols, image.row(y));
  return image;
}

}  // namespace station
