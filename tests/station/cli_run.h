#pragma once
// Runs the `station` command line in-process for tests: exit code, stdout and stderr.

#include <sstream>
#include <string>
#include <vector>

#include "station/app.h"

namespace station::testing {

struct CliRun {
  int code;
  std::string out, err;
};

inline CliRun runCli(std::vector<std::string> args) {
  args.insert(args.begin(), "station");
  std::ostringstream out, err;
  const int code = runStation(args, out, err);
  return {code, out.str(), err.str()};
}

}  // namespace station::testing
