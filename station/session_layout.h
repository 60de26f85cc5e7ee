#pragma once
// Where everything of one session lives on disk (DESIGN.md §5). One place, so every stage and command
// agrees on the names.

#include <filesystem>
#include <string>

namespace station {

struct SessionLayout {
  std::filesystem::path dir;

  std::filesystem::path config() const { return dir / "session.yaml"; }  // the config as run
  std::filesystem::path origin() const { return dir / "run.json"; }      // base dir, overrides, version
  std::filesystem::path calibration() const { return dir / "calibration.json"; }
  std::filesystem::path raw() const { return dir / "raw"; }
  std::filesystem::path scan() const { return dir / "scan.ply"; }
  std::filesystem::path photos() const { return dir / "photos"; }
  // photos/<kScanViewPrefix><view>.png: a view rendered of the scan when no camera gave a photo.
  static constexpr const char* kScanViewPrefix = "scan_";
  std::filesystem::path body() const { return dir / "body"; }
  std::filesystem::path fit() const { return body() / "fit.json"; }  // the FittedBody (shape + pose)
  std::filesystem::path features() const { return body() / "features.json"; }
  std::filesystem::path texture() const { return body() / "avatar.png"; }
  std::filesystem::path avatarCapture() const { return body() / "avatar_capture.ply"; }
  std::filesystem::path avatarPhoto() const { return body() / "avatar_photo.ply"; }
  std::filesystem::path truth() const { return dir / "truth"; }
  std::filesystem::path stages() const { return dir / "stages"; }  // one JSON summary per finished stage
  std::filesystem::path stage(const std::string& name) const { return stages() / (name + ".json"); }
  std::filesystem::path report() const { return dir / "report.json"; }
  std::filesystem::path reportHtml() const { return dir / "report.html"; }
  std::filesystem::path preview() const { return dir / "preview"; }
};

}  // namespace station
