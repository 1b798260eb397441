// thinvol: parses the command line and runs one subcommand (src/Cli.cpp).
#include "xr_app/Cli.hpp"

int main(int argc, char** argv) {
  return thinvol::app::runCli(argc, argv);
}
