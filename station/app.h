#pragma once
// The `station` command line: builds the CLI11 app with every subcommand and runs it.

#include <iosfwd>
#include <string>
#include <vector>

namespace station {

// Runs the program with argv-style arguments (args[0] is the program name); output goes to out/err.
// Returns the process exit code (see exit_codes.h).
int runStation(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace station
