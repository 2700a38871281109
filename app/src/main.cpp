// blot: the command-line entry point. Subcommands follow DESIGN.md ("Command line"); errors
// go to stderr as "blot: FILE:LINE:COL: message" with a non-zero exit status.
#include <cstdio>
#include <exception>

#include "commands.h"

int main(int argc, char** argv) {
  try {
    return blot::app::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "blot: %s\n", e.what());
    return 1;
  }
}
