#include "xr_app/Cli.hpp"

#include <cstdio>

namespace thinvol::app {

int runCli(int, char**) {
  std::fprintf(stderr, "thinvol: under construction\n");
  return 1;
}

}  // namespace thinvol::app
