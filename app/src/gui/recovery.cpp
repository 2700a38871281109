#include "recovery.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "blot/blobtree/error.h"

namespace blot::app::gui {

namespace fs = std::filesystem;

Recovery::Recovery(std::string path, double intervalSeconds)
    : path_(path.empty() ? defaultPath() : std::move(path)), interval_(intervalSeconds) {}

std::string Recovery::defaultPath() {
  const char* state = std::getenv("XDG_STATE_HOME");
  const char* home = std::getenv("HOME");
  fs::path dir = state && *state ? fs::path(state) : fs::path(home && *home ? home : ".") / ".local" / "state";
  return (dir / "blot" / "recovery.json").string();
}

bool Recovery::pending() const {
  std::error_code ec;
  return fs::is_regular_file(path_, ec);
}

blobtree::Scene Recovery::load() const { return blobtree::loadScene(path_); }

void Recovery::remove() const {
  std::error_code ec;
  fs::remove(path_, ec);
}

std::string Recovery::tick(const blobtree::Scene& scene, std::uint64_t revision, bool modified, double now) {
  if (!enabled_) return {};
  // Nothing unsaved: no recovery file is needed any more.
  if (!modified) {
    if (written_) remove(), written_ = false;
    savedRevision_ = revision;
    return {};
  }
  if (revision == savedRevision_ && written_) return {};
  if (now - lastWrite_ < interval_) return {};
  lastWrite_ = now;
  try {
    std::error_code ec;
    fs::create_directories(fs::path(path_).parent_path(), ec);
    blobtree::saveScene(scene, path_);
    written_ = true;
    savedRevision_ = revision;
  } catch (const Error& e) {
    return std::string("autosave failed: ") + e.what();
  }
  return {};
}

}  // namespace blot::app::gui
