#include "xr_app/Cli.hpp"

#include <cstdio>
#include <exception>

#include "Commands.hpp"
#include "scene/Check.hpp"

namespace thinvol::app {

namespace {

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
