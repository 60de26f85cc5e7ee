#include "sim/preview.h"

#include "core/log.h"
#include "core/render/render.h"
#include "sim/sim_config.h"
#include "sim/truth.h"

namespace station::sim {

Result<PreviewSummary> writeSimPreview(const SimBooth& booth, const std::filesystem::path& outDir) {
  PreviewSummary summary;
  const std::filesystem::path truthDir = outDir / "truth";
  STATION_TRY(writeBodyTruth(booth, truthDir));
  std::size_t ideal = 0, lost = 0;
  const Rig& rig = booth.rig();
  for (std::size_t h = 0; h < rig.heads.size(); ++h) {
    STATION_ASSIGN_OR_RETURN(DegradedFrame frame, booth.rangeFrame(h, 0));
    const std::string& name = rig.heads[h].name;
    STATION_TRY(writePng(outDir / "depth" / (name + ".png"), depthFalseColour(frame.depth)));
    STATION_TRY(writePng16(outDir / "raw" / (name + ".png"), frame.depth));
    STATION_TRY(writeFrameTruth(name, frame, truthDir));
    for (std::size_t i = 0; i < frame.ideal.size(); ++i) {
      ideal += frame.ideal.pixels()[i] != 0;
      lost += frame.holeMask.pixels()[i] != 0;
    }
    ++summary.depthFrames;
  }
  for (std::size_t p = 0; p < rig.photos.size(); ++p) {
    STATION_ASSIGN_OR_RETURN(auto photo, booth.photo(p));
    STATION_TRY(writePng(outDir / "photos" / (rig.photos[p].name + ".png"), *photo));
    STATION_ASSIGN_OR_RETURN(ImageRgb8 plate, booth.backgroundPlate(p));
    STATION_TRY(writePng(outDir / "plates" / (rig.photos[p].name + ".png"), plate));
    ++summary.photos;
  }
  PreviewOptions po;
  STATION_ASSIGN_OR_RETURN(ImageRgb8 strip, renderPreview(booth.body().mesh, booth.caster(), po));
  STATION_TRY(writePng(outDir / "body_preview.png", strip));
  summary.holeFraction = ideal ? static_cast<double>(lost) / static_cast<double>(ideal) : 0.0;
  logger("sim")->info("sim-preview: {} depth frames, {} photos in {} ({:.1f}% of returns lost)",
                      summary.depthFrames, summary.photos, outDir.string(), 100.0 * summary.holeFraction);
  return summary;
}

Result<PreviewSummary> writeSimPreview(const Config& config, const std::filesystem::path& baseDir,
                                       const std::filesystem::path& outDir) {
  STATION_ASSIGN_OR_RETURN(SimOptions options, simOptionsFromConfig(config, baseDir));
  STATION_ASSIGN_OR_RETURN(std::shared_ptr<SimBooth> booth, SimBooth::create(options));
  return writeSimPreview(*booth, outDir);
}

}  // namespace station::sim
