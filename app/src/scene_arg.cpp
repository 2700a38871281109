// SCENE arguments: scene files, or scene scripts run in the embedded Python interpreter.
#include <cmath>

#include "blot/blobtree/error.h"
#include "blot/python/script.h"
#include "commands.h"

namespace blot::app {

namespace {
// --timeout of the command being run (one command per process).
double gScriptTimeout = 0;
std::string gTaskNote;
}  // namespace

void setTaskNote(std::string note) { gTaskNote = std::move(note); }
const std::string& taskNote() { return gTaskNote; }

void addFrameOption(CLI::App* cmd, int& frame) {
  cmd->add_option("--frame", frame, "frame number a .py scene script reads as blot.frame (default 0)");
  cmd->add_option("--timeout", gScriptTimeout, "seconds a .py scene script may run before it is stopped (default: no limit)");
}

double scriptTimeout() { return gScriptTimeout; }

blobtree::Scene loadSceneArg(const std::string& path, int frame) {
  if (!(gScriptTimeout >= 0) || !std::isfinite(gScriptTimeout))
    throw Error("--timeout must be a non-negative number of seconds (0: no limit)");
  python::ScriptOptions o;
  o.frame = frame;
  o.timeoutSeconds = gScriptTimeout;
  return python::loadSceneOrScript(path, o);
}

}  // namespace blot::app
