// blot mesh: polygonize a scene and write OBJ, PLY, STL or glTF binary.
#include "commands.h"

namespace blot::app {

void addMeshCommand(CLI::App&, Action&) {}

}  // namespace blot::app
