#include "station/stage_config.h"

#include "acquisition/fusion/fusion.h"
#include "acquisition/import/scan_import.h"
#include "fitting/photo/photo_clone.h"
#include "fitting/refine/refine.h"

namespace station {

namespace {

ConfigSchema exportSchema() {
  ConfigSchema s;
  ConfigKey formats;
  formats.path = "export.formats";
  formats.type = ConfigType::kStringList;
  formats.defaultValue = "[wrl, x3d, glb]";
  formats.choices = {"wrl", "x3d", "glb"};
  formats.doc = "avatar files written to body/: H-Anim 1.1 VRML97, X3D 4 / HAnim 2.0, glTF 2.0 binary";
  s.add(formats);
  s.addString("export.motion", "builtin",
              "motion the avatar plays: builtin (a walk cycle) or a BVH file (relative to the config)");
  s.addDouble("export.fps", 30, 1, 120, "Hz", "frame rate of the exported motion");
  s.addBool("export.check_motion", true,
            "play the exported motion on the avatar and the generic body and report (and warn about) "
            "triangles only the avatar folds");
  s.addInt("export.motion_fold_tolerance", 100, 0, 1000000, "triangles",
           "warn when the avatar folds more triangles than this in one frame of the motion (the report "
           "always shows the count)");
  s.addString("export.name", "avatar", "humanoid name written into the exports (letters, digits, _ and -)");
  return s;
}

ConfigSchema reportSchema() {
  ConfigSchema s;
  s.addBool("report.html", true, "write report.html (self-contained, with renders and a 3D viewer)");
  s.addInt("report.render_width", 360, 64, 2048, "px", "width of each preview render view");
  s.addInt("report.render_height", 540, 64, 4096, "px", "height of each preview render view");
  s.addDouble("report.beside_scale", 0.5, 0.1, 1.0, "",
              "size of the photo-beside-avatar previews relative to the photos (1 = full resolution)");
  return s;
}

}  // namespace

ConfigSchema stageSchemas() {
  ConfigSchema s;
  s.merge(acquisition::fusionConfigSchema());
  s.merge(acquisition::importConfigSchema());
  s.merge(photo::photoConfigSchema());
  s.merge(refine::refineConfigSchema());
  s.merge(exportSchema());
  s.merge(reportSchema());
  return s;
}

}  // namespace station
