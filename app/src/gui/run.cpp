// runModeler(): checks the inputs, then opens the modeler, or without a display writes the
// headless outputs instead.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>
#include <vector>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"
#include "blot/python/script.h"
#include "headless.h"
#include "../commands.h"
#include "modeler.h"
#include "options.h"

namespace blot::app::gui {

namespace {

using blobtree::sameFile;  // device and inode, through symbolic and hard links

// An output's folder takes a new file: a probe is created and removed there (the writes
// themselves are atomic renames in that folder).
void checkWritable(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0)
    throw Error(option + ": the folder " + dir.string() + " cannot be used (" + std::strerror(errno) + ")", FileLoc{path});
  if (!S_ISDIR(st.st_mode)) throw Error(option + ": " + dir.string() + " is not a folder", FileLoc{path});
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw Error(option + ": this is a folder, not a file", FileLoc{path});
  const std::string probe = (dir / ("." + p.filename().string() + ".probe" + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) throw Error(option + ": cannot write in the folder " + dir.string() + " (" + std::strerror(errno) + ")", FileLoc{path});
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace

int runModeler(const ModelerOptions& o) {
  // 1. Everything the run reads is checked before a window opens or a file is written.
  polygonize::checkResolution(o.resolution, "--resolution");
  if (!(o.scriptTimeout >= 0) || !std::isfinite(o.scriptTimeout))
    throw Error("--timeout must be a non-negative number of seconds (0: no limit)");
  if (!(o.autosaveSeconds >= 0.1 && o.autosaveSeconds <= 3600))
    throw Error("--autosave must be between 0.1 and 3600 seconds");
  if (o.width < 320 || o.height < 240 || o.width > 16384 || o.height > 16384)
    throw Error("--width and --height must be at least 320 x 240 pixels (and at most 16384)");
  if (!o.screenshot.empty() && !hasExtension(o.screenshot, ".png"))
    throw Error("the screenshot must be a .png file", FileLoc{o.screenshot});
  if (!o.save.empty() && !hasExtension(o.save, ".json")) throw Error("--save writes a scene file: give a .json path", FileLoc{o.save});
  // The outputs go to folders that take them, and never over an input of this run (nor over
  // each other): a scene or session read and then overwritten would be lost.
  const std::vector<std::pair<std::string, const std::string*>> outputs = {
      {"--record", &o.record}, {"--save", &o.save}, {"--screenshot", &o.screenshot}, {"--recovery-file", &o.recoveryFile}};
  const std::vector<std::pair<std::string, const std::string*>> inputs = {{"the scene being opened", &o.scene},
                                                                          {"the session being replayed", &o.replay}};
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [opt, out] = outputs[i];
    if (out->empty()) continue;
    for (const auto& [what, in] : inputs)
      if (!in->empty() && sameFile(*out, *in))
        throw Error(opt + " would write over " + what + (*in == *out ? "" : " (" + *in + ", the same file)") +
                        ": give another file",
                    FileLoc{*out});
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].second->empty() && (*outputs[j].second == *out || sameFile(*outputs[j].second, *out)))
        throw Error(opt + " and " + outputs[j].first + " name the same file: give each its own", FileLoc{*out});
    if (opt != "--recovery-file") checkWritable(*out, opt);
  }
  std::optional<Session> session;
  if (!o.replay.empty()) session = loadSession(o.replay);
  // A scene file is read now; a .py script runs in the window, where it can be cancelled
  // (without a window, in writeHeadless).
  if (!o.scene.empty() && !python::isScript(o.scene)) (void)blobtree::loadScene(o.scene);
  // 2. No display: the scene's mesh, image and drawing instead.
  std::string why = noDisplayReason();
  const bool needsWindow = session || !o.record.empty() || !o.screenshot.empty() || o.recover;
  if (!why.empty()) {
    if (needsWindow)
      throw Error(why + ": --replay, --record, --screenshot and --recover need a window (run under xvfb-run)");
    return writeHeadless(o.scene, o.headlessOut, why, o.resolution, o.scriptTimeout);
  }
  try {
    Modeler m(o, std::move(session));
    return m.run();
  } catch (const NoWindow& e) {
    if (needsWindow || o.batch()) throw;
    return writeHeadless(o.scene, o.headlessOut, e.message(), o.resolution, o.scriptTimeout);
  }
}

}  // namespace blot::app::gui
