#include "sim/truth.h"

#include <nlohmann/json.hpp>

#include "core/camera_json.h"
#include "core/fs.h"
#include "core/meshio/mesh_io.h"

namespace station::sim {
namespace {

nlohmann::json points(const std::vector<NamedPoint>& list) {
  nlohmann::json out = nlohmann::json::object();
  for (const NamedPoint& p : list)
    out[p.name] = {p.position.x(), p.position.y(), p.position.z()};
  return out;
}

}  // namespace

Status writeBodyTruth(const SimBooth& booth, const std::filesystem::path& dir) {
  const SimBody& body = booth.body();
  STATION_TRY(writePly(dir / "reference.ply", body.mesh));
  nlohmann::json joints = {
      {"frame", "H-Anim world, metres"}, {"body", body.description}, {"joints", points(body.joints)}};
  STATION_TRY(writeFileAtomic(dir / "joints.json", joints.dump(2) + "\n"));
  nlohmann::json landmarks = {
      {"frame", "H-Anim world, metres"}, {"body", body.description}, {"landmarks", points(body.landmarks)}};
  STATION_TRY(writeFileAtomic(dir / "landmarks.json", landmarks.dump(2) + "\n"));
  nlohmann::json rig = {{"seed", booth.options().seed}, {"noise", booth.options().noisePreset}};
  for (const RangeHead& h : booth.rig().heads) {
    nlohmann::json j = cameraToJson(h.camera);
    j["min_range_m"] = h.minRangeMetres;
    j["max_range_m"] = h.maxRangeMetres;
    j["depth_scale_m"] = 0.001;
    rig["range_heads"][h.name] = j;
  }
  for (const PhotoCamera& p : booth.rig().photos)
    rig["photo_cameras"][p.name] = cameraToJson(p.camera);
  return writeFileAtomic(dir / "rig.json", rig.dump(2) + "\n");
}

Status writeFrameTruth(const std::string& headName, const DegradedFrame& frame,
                       const std::filesystem::path& dir) {
  STATION_TRY(writePng16(dir / "ideal" / (headName + ".png"), frame.ideal));
  return writePng(dir / "holes" / (headName + ".png"), frame.holeMask);
}

Status writeTruth(const SimBooth& booth, const std::filesystem::path& dir) {
  STATION_TRY(writeBodyTruth(booth, dir));
  for (std::size_t h = 0; h < booth.rig().heads.size(); ++h) {
    STATION_ASSIGN_OR_RETURN(DegradedFrame frame, booth.rangeFrame(h, 0));
    STATION_TRY(writeFrameTruth(booth.rig().heads[h].name, frame, dir));
  }
  return ok();
}

}  // namespace station::sim
