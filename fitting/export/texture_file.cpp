#include "fitting/export/texture_file.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vector>

namespace station::exporter::detail {

std::string textureFileName(const std::filesystem::path& scenePath) {
  return scenePath.stem().string() + ".png";
}

Status writeTextureBeside(const std::filesystem::path& scenePath, const std::string& url,
                          const Image<std::uint8_t>& texture) {
  const std::filesystem::path relative(url);
  if (url.empty() || relative.is_absolute() || url.find("..") != std::string::npos ||
      url.find(':') != std::string::npos) {
    return Error(ErrorCode::kInvalidArgument, "export: texture URL '" + url +
                                                  "' must be a plain relative file name to write it beside " +
                                                  scenePath.string());
  }
  return writePng(scenePath.parent_path() / relative, texture);
}

Result<std::string> encodePngBytes(const Image<std::uint8_t>& image) {
  if (image.empty() || (image.channels() != 3 && image.channels() != 4)) {
    return Error(ErrorCode::kInvalidArgument, "export: PNG texture must be a non-empty RGB or RGBA image");
  }
  try {
    const int type = image.channels() == 3 ? CV_8UC3 : CV_8UC4;
    // OpenCV wants BGR(A); the image is RGB(A). The Mat wraps our pixels without copying.
    cv::Mat rgb(image.height(), image.width(), type, const_cast<std::uint8_t*>(image.data()));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, image.channels() == 3 ? cv::COLOR_RGB2BGR : cv::COLOR_RGBA2BGRA);
    std::vector<std::uint8_t> bytes;
    if (!cv::imencode(".png", bgr, bytes)) {
      return Error(ErrorCode::kInternal, "export: OpenCV could not encode the texture as PNG");
    }
    return std::string(bytes.begin(), bytes.end());
  } catch (const cv::Exception& e) {
    return Error(ErrorCode::kInternal, std::string("export: PNG encoding failed: ") + e.what());
  }
}

}  // namespace station::exporter::detail
