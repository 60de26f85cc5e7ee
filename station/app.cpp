#include "station/app.h"

#include <CLI/CLI.hpp>

#include <ostream>

#include "core/log.h"
#include "station/commands.h"
#include "station/exit_codes.h"

namespace station {

int runStation(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app{"station: turns a booth capture of a visitor into one animatable H-Anim body", "station"};
  app.require_subcommand(1);
  LogOptions logOptions;
  app.add_option("--log-level", logOptions.level,
                 "trace|debug|info|warn|error|off (default: $STATION_LOG or info)");
  app.add_flag("--log-json", logOptions.json, "log as JSON lines");
  app.add_option("--log-file", logOptions.file, "also append the log to this file");

  CommandAction action;
  auto* version =
      app.add_subcommand("version", "print the station version and the versions it was built with");
  version->callback([&] {
    action = [](std::ostream& o, std::ostream&) {
      o << "station " << STATION_VERSION << "\n";
      return kExitOk;
    };
  });
  addInfoCommand(app, action);
  addRenderCommand(app, action);
  addGenericCommand(app, action);
  addSimPreviewCommand(app, action);
  addRunCommands(app, action);
  addSessionsCommand(app, action);
  addDevicesCommand(app, action);
  addValidateCommand(app, action);
  addConfigKeysCommand(app, action);

  std::vector<std::string> reversed(args.rbegin(), args.rend() - (args.empty() ? 0 : 1));
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    out << app.help();  // delegates to the chosen subcommand's help
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    err << "station: " << e.what() << "\n"
        << "Run 'station --help' for the commands and options.\n";
    return kExitUsage;
  }
  if (Status s = setupLogging(logOptions); !s) {
    err << "station: " << s.error().toString() << "\n";
    return kExitUsage;
  }
  if (!action) {
    out << app.help();
    return kExitUsage;
  }
  return action(out, err);
}

}  // namespace station
