#include "xr_app/Cli.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "Commands.hpp"
#include "scene/Check.hpp"

namespace thinvol::app {

namespace {

// Every number option must be finite: CLI11's range checks let NaN through
// (every comparison with it is false) and "inf" parses as a double.
// Checked over the parsed command's options by their type (FLOAT, also
// FLOAT x 3 and FLOAT:... with a check), token by token.
bool finiteOptions(const CLI::App& app) {
  for (const CLI::Option* o : app.get_options()) {
    if (o->count() == 0 || o->get_type_name().find("FLOAT") == std::string::npos) continue;
    for (const std::string& token : o->results()) {
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end != token.c_str() && !std::isfinite(v)) {
        std::fprintf(stderr, "error: %s: must be a finite number, got '%s'\n",
                     o->get_name().c_str(), token.c_str());
        return false;
      }
    }
  }
  for (const CLI::App* sub : app.get_subcommands())
    if (!finiteOptions(*sub)) return false;
  return true;
}

int reportError(const Error& e) {
  std::fprintf(stderr, "error: %s\n", e.message().c_str());
  return e.code == ErrorCode::Internal ? 1 : 2;
}

}  // namespace

int runCli(int argc, char** argv) {
  CLI::App app{
      "thinvol: thin-volume visualization on curved domains (Herter et al. 2021).\n"
      "Without a subcommand, runs the main job on the built-in demo."};
  app.set_version_flag("--version", std::string("thinvol ") + THINVOL_VERSION);
  GlobalOptions g;
  app.add_flag("-v,--verbose", g.verbose, "More output");
  app.add_flag("-q,--quiet", g.quiet, "Only errors");
  app.require_subcommand(0, 1);
  app.fallthrough();
  std::vector<std::pair<CLI::App*, CommandRun>> commands;
  auto add = [&](CommandRun run) {
    commands.emplace_back(app.get_subcommands({}).back(), std::move(run));
  };
  add(addRenderCommand(app, g));
  add(addDemoCommand(app, g));
  add(addCheckCommand(app, g));
  add(addFlattenCommand(app, g));
  add(addExportCommand(app, g));
  add(addApplyCommand(app, g));
  add(addBenchCommand(app, g));
  add(addConvertCommand(app, g));
  add(addDesktopCommand(app, g));
  add(addXrCommand(app, g));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  if (!finiteOptions(app)) return 2;
  try {
    for (auto& [cmd, run] : commands) {
      if (!cmd->parsed()) continue;
      Result<int> r = run();
      return r.ok() ? *r : reportError(r.error());
    }
    Result<int> r = runMainJob(g);
    return r.ok() ? *r : reportError(r.error());
  } catch (const InternalError& e) {
    std::fprintf(stderr, "error: internal: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal: %s\n", e.what());
    return 1;
  }
}

}  // namespace thinvol::app
