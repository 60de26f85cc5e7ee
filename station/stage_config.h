#pragma once
// Config keys of the session stages beyond capture: fusion, scan import, photo-cloning, refinement,
// export and report (each module owns its keys; this file gathers them and adds export/report).

#include "core/config.h"

namespace station {

// fusion.*, scan_import.*, fitting.photo.*, fitting.refine.*, export.*, report.*
ConfigSchema stageSchemas();

}  // namespace station
