// SCENE arguments: scene files, or scene scripts run in the embedded Python interpreter.
#include "blot/python/script.h"
#include "commands.h"

namespace blot::app {

void addFrameOption(CLI::App* cmd, int& frame) {
  cmd->add_option("--frame", frame, "frame number a .py scene script reads as blot.frame (default 0)");
}

blobtree::Scene loadSceneArg(const std::string& path, int frame) {
  python::ScriptOptions o;
  o.frame = frame;
  return python::loadSceneOrScript(path, o);
}

}  // namespace blot::app
