// runModeler(): checks the inputs, then opens the modeler, or without a display writes the
// headless outputs instead.
#include <cstdio>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"
#include "blot/python/script.h"
#include "headless.h"
#include "modeler.h"
#include "options.h"

namespace blot::app::gui {

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

int runModeler(const ModelerOptions& o) {
  // 1. Everything the run reads is checked before a window opens or a file is written.
  polygonize::checkResolution(o.resolution, "--resolution");
  if (!(o.autosaveSeconds >= 0.1 && o.autosaveSeconds <= 3600))
    throw Error("--autosave must be between 0.1 and 3600 seconds");
  if (o.width < 320 || o.height < 240 || o.width > 16384 || o.height > 16384)
    throw Error("--width and --height must be at least 320 x 240 pixels (and at most 16384)");
  if (!o.screenshot.empty() && !endsWith(o.screenshot, ".png"))
    throw Error("the screenshot must be a .png file", FileLoc{o.screenshot});
  if (!o.save.empty() && !endsWith(o.save, ".json")) throw Error("--save writes a scene file: give a .json path", FileLoc{o.save});
  std::optional<Session> session;
  if (!o.replay.empty()) session = loadSession(o.replay);
  if (!o.scene.empty()) (void)python::loadSceneOrScript(o.scene);  // a scene file or a .py script
  // 2. No display: the scene's mesh, image and drawing instead.
  std::string why = noDisplayReason();
  const bool needsWindow = session || !o.record.empty() || !o.screenshot.empty() || o.recover;
  if (!why.empty()) {
    if (needsWindow)
      throw Error(why + ": --replay, --record, --screenshot and --recover need a window (run under xvfb-run)");
    return writeHeadless(o.scene, o.headlessOut, why, o.resolution);
  }
  try {
    Modeler m(o, std::move(session));
    return m.run();
  } catch (const NoWindow& e) {
    if (needsWindow || o.batch()) throw;
    return writeHeadless(o.scene, o.headlessOut, e.message(), o.resolution);
  }
}

}  // namespace blot::app::gui
