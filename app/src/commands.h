#pragma once

namespace blot::app {

// Parses the command line and runs a subcommand; returns the process exit status.
int run(int argc, char** argv);

}  // namespace blot::app
