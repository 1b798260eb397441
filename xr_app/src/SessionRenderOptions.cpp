#include "SessionRenderOptions.hpp"

namespace thinvol::app {

bool optionGiven(const CLI::App* cmd, const char* name) {
  if (!cmd) return false;
  const CLI::Option* o = cmd->get_option_no_throw(name);
  return o && o->count() > 0;
}

void keepSessionRenderOptions(RenderParams& params, const RenderParams& session,
                              const CLI::App* cmd) {
  if (!optionGiven(cmd, "--preintegrated"))
    params.preintegrated = session.preintegrated && params.mode == RenderMode::Dvr;
  if (!optionGiven(cmd, "--constant-thickness"))
    params.constantThickness = session.constantThickness;
  if (!optionGiven(cmd, "--no-ess")) params.emptySpaceSkipping = session.emptySpaceSkipping;
  if (!optionGiven(cmd, "--wireframe")) params.wireframe = session.wireframe;
}

}  // namespace thinvol::app
