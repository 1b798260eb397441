// thinvol: parses the command line and runs one subcommand (src/Cli.cpp).
#include "scene/ReaderCrash.hpp"
#include "xr_app/Cli.hpp"

int main(int argc, char** argv) {
  thinvol::installReaderCrashHandler();
  return thinvol::app::runCli(argc, argv);
}
