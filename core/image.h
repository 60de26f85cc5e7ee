#pragma once
// Image<T>: a dense row-major image with C channels of type T, plus lossless file I/O.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/result.h"

namespace station {

// Dense row-major image; pixel (x, y) channel c is at data[(y * width + x) * channels + c].
template <class T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, int channels = 1, T fill = T{})
      : width_(width),
        height_(height),
        channels_(channels),
        data_(static_cast<std::size_t>(width) * height * channels, fill) {}

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  bool empty() const { return data_.empty(); }
  std::size_t size() const { return data_.size(); }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }

  T& at(int x, int y, int c = 0) { return data_[index(x, y, c)]; }
  const T& at(int x, int y, int c = 0) const { return data_[index(x, y, c)]; }
  T* row(int y) { return data_.data() + static_cast<std::size_t>(y) * width_ * channels_; }
  const T* row(int y) const { return data_.data() + static_cast<std::size_t>(y) * width_ * channels_; }
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  std::vector<T>& pixels() { return data_; }
  const std::vector<T>& pixels() const { return data_; }

  bool operator==(const Image& other) const = default;

 private:
  std::size_t index(int x, int y, int c) const {
    return (static_cast<std::size_t>(y) * width_ + x) * channels_ + c;
  }
  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  std::vector<T> data_;
};

using ImageRgb8 = Image<std::uint8_t>;    // 3 channels, R G B
using ImageGray8 = Image<std::uint8_t>;   // 1 channel
using DepthImage = Image<std::uint16_t>;  // 1 channel, millimetres, 0 = no return

// Writes an 8-bit image with 1 (grey), 3 (RGB) or 4 (RGBA) channels as PNG, atomically.
Status writePng(const std::filesystem::path& path, const Image<std::uint8_t>& image);
// The image resampled to width x height (area averaging when shrinking, bilinear when growing).
Image<std::uint8_t> resizeImage(const Image<std::uint8_t>& image, int width, int height);
// Writes a 16-bit single-channel image (depth) as a lossless 16-bit PNG, atomically.
Status writePng16(const std::filesystem::path& path, const Image<std::uint16_t>& image);
// Reads an 8-bit PNG/JPEG as RGB (3 channels) or grey when the file is grey and keepGrey is set.
Result<Image<std::uint8_t>> readImage8(const std::filesystem::path& path, bool keepGrey = false);
// Reads a 16-bit single-channel PNG exactly as stored.
Result<Image<std::uint16_t>> readPng16(const std::filesystem::path& path);

}  // namespace station
