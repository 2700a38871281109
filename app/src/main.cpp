// blot: the command-line entry point. Subcommands follow DESIGN.md ("Command line"); errors
// go to stderr as "blot: FILE:LINE:COL: message" with a non-zero exit status.
#include <cstdio>
#include <exception>
#include <new>

#include "commands.h"

int main(int argc, char** argv) {
  try {
    return blot::app::run(argc, argv);
  } catch (const std::bad_alloc&) {
    // Say what was too big and what to lower, not "std::bad_alloc".
    const std::string& what = blot::app::taskNote();
    std::fprintf(stderr, "blot: out of memory%s%s; lower --resolution (or the image size or --particles) and try again\n",
                 what.empty() ? "" : " while ", what.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "blot: %s\n", e.what());
    return 1;
  }
}
