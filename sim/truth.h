#pragma once
// Ground truth written beside a simulated capture: truth/reference.ply (posed body, world frame, metres),
// joints.json, landmarks.json, rig.json (every device's calibration), ideal/<head>.png (16-bit mm) and
// holes/<head>.png (255 = the ideal frame had a return the degraded frame lost).

#include <filesystem>

#include "core/result.h"
#include "sim/booth.h"

namespace station::sim {

// Writes the body truth (reference.ply, joints.json, landmarks.json, rig.json) under truthDir.
Status writeBodyTruth(const SimBooth& booth, const std::filesystem::path& truthDir);

// Writes the ideal frame and hole mask of one head's frame under truthDir/ideal and truthDir/holes.
Status writeFrameTruth(const std::string& headName, const DegradedFrame& frame,
                       const std::filesystem::path& truthDir);

// Everything: body truth plus frame 0 of every head.
Status writeTruth(const SimBooth& booth, const std::filesystem::path& truthDir);

}  // namespace station::sim
