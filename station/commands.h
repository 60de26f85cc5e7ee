#pragma once
// Subcommands of `station`, each registered on the CLI11 app by its own file.

#include <CLI/CLI.hpp>

#include <functional>
#include <iosfwd>

namespace station {

// What a registered subcommand runs after parsing: returns the exit code.
using CommandAction = std::function<int(std::ostream& out, std::ostream& err)>;

// Each adds one subcommand to app and stores the action to run when that subcommand is chosen.
void addInfoCommand(CLI::App& app, CommandAction& action);
void addRenderCommand(CLI::App& app, CommandAction& action);
void addGenericCommand(CLI::App& app, CommandAction& action);
void addSimPreviewCommand(CLI::App& app, CommandAction& action);
void addRunCommands(CLI::App& app, CommandAction& action);  // run, resume, fit
void addSessionsCommand(CLI::App& app, CommandAction& action);
void addDevicesCommand(CLI::App& app, CommandAction& action);
void addValidateCommand(CLI::App& app, CommandAction& action);
void addConfigKeysCommand(CLI::App& app, CommandAction& action);

}  // namespace station
