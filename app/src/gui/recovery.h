// Autosave and crash recovery. While the document has changes that are not saved, it is
// written every few seconds (atomically: a temporary file renamed over the target) to a
// recovery file, a plain scene file. A clean exit removes it; so a recovery file found at
// start means the last session did not exit cleanly, and its work is offered back.
#pragma once

#include <cstdint>
#include <string>

#include "blot/blobtree/scene.h"

namespace blot::app::gui {

class Recovery {
 public:
  // `path` empty: $XDG_STATE_HOME/blot/recovery.json (or ~/.local/state/blot/recovery.json).
  Recovery(std::string path, double intervalSeconds);

  static std::string defaultPath();
  const std::string& path() const { return path_; }

  // A recovery file from an earlier session is there.
  bool pending() const;
  // Reads it (throws blot::Error with its location).
  blobtree::Scene load() const;
  // Removes the recovery file (after it was restored or discarded, or on a clean exit).
  void remove() const;

  // Autosave is off while an earlier session's file waits to be restored or discarded.
  void setEnabled(bool on) { enabled_ = on; }
  bool enabled() const { return enabled_; }

  // Called every frame: writes `scene` when `revision` changed, `modified` is set and the
  // interval has passed since the last write; removes the file when nothing is unsaved.
  // Returns an error message (empty on success or when nothing was due).
  std::string tick(const blobtree::Scene& scene, std::uint64_t revision, bool modified, double nowSeconds);

 private:
  std::string path_;
  double interval_;
  bool enabled_ = true;
  bool written_ = false;
  std::uint64_t savedRevision_ = 0;
  double lastWrite_ = -1e300;
};

}  // namespace blot::app::gui
