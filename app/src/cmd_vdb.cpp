// blot vdb: the field as an OpenVDB grid (filled by the VDB export work).
#include "commands.h"

namespace blot::app {

void addVdbCommand(CLI::App&, Action&) {}

}  // namespace blot::app
