// How the blot programs (blot, blot-vdb) end on an exception: "blot: FILE:LINE:COL: message"
// on stderr and exit status 1; out of memory names what was being built and what to lower.
#pragma once

#include <cstdio>
#include <exception>
#include <new>

#include "commands.h"

namespace blot::app {

template <class Run>
int runReportingErrors(const Run& run) {
  try {
    return run();
  } catch (const std::bad_alloc&) {
    // Say what was too big and what to lower, not "std::bad_alloc".
    const std::string& what = taskNote();
    std::fprintf(stderr, "blot: out of memory%s%s; lower --resolution (or the image size or --particles) and try again\n",
                 what.empty() ? "" : " while ", what.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "blot: %s\n", e.what());
    return 1;
  }
}

}  // namespace blot::app
