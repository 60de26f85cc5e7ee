#include "core/camera_json.h"

namespace station {

nlohmann::json cameraToJson(const CameraModel& c) {
  const Eigen::Matrix4d m = c.worldFromCamera.matrix();
  nlohmann::json pose = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    pose.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return {{"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"distortion", {c.k1, c.k2, c.p1, c.p2, c.k3}},
          {"world_from_camera", pose}};
}

CameraModel cameraFromJson(const nlohmann::json& j) {
  CameraModel c;
  c.width = j.at("width").get<int>();
  c.height = j.at("height").get<int>();
  c.fx = j.at("fx").get<double>();
  c.fy = j.at("fy").get<double>();
  c.cx = j.at("cx").get<double>();
  c.cy = j.at("cy").get<double>();
  const nlohmann::json& d = j.at("distortion");
  c.k1 = d.at(0).get<double>();
  c.k2 = d.at(1).get<double>();
  c.p1 = d.at(2).get<double>();
  c.p2 = d.at(3).get<double>();
  c.k3 = d.at(4).get<double>();
  Eigen::Matrix4d m;
  const nlohmann::json& pose = j.at("world_from_camera");
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k)
      m(r, k) = pose.at(r).at(k).get<double>();
  c.worldFromCamera.matrix() = m;
  return c;
}

}  // namespace station
