// thinvol demo NAME --out DIR: writes a built-in phantom to files.
#include <cstdio>

#include "Commands.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::app {

CommandRun addDemoCommand(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string name, out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Write a built-in phantom (volume.nrrd, curved.obj, flat.obj, truth.png, meta.json)");
  cmd->add_option("name", o->name, "scroll, papyrus, dome or battery")->required();
  cmd->add_option("--out", o->out, "Output folder (created)")->required();
  return [o, &g]() -> Result<int> {
    auto phantom = makePhantom(o->name);
    if (!phantom.ok()) return phantom.error();
    TV_TRY(writePhantom(*phantom, o->out));
    if (!g.quiet)
      std::fprintf(stderr, "wrote phantom '%s' to %s\n", o->name.c_str(), o->out.c_str());
    return 0;
  };
}

}  // namespace thinvol::app
