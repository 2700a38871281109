// blot: the command-line entry point. Subcommands follow DESIGN.md ("Command line"); errors
// go to stderr as "blot: FILE:LINE:COL: message" with a non-zero exit status.
#include "commands.h"
#include "report_errors.h"

int main(int argc, char** argv) {
  return blot::app::runReportingErrors([&] { return blot::app::run(argc, argv); });
}
