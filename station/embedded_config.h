#pragma once
// config/demo.yaml, compiled into the program (generated at build time from the file).

namespace station {

// The text of config/demo.yaml as it was when the program was built.
const char* embeddedDemoConfig();

}  // namespace station
