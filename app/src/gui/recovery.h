// Autosave and crash recovery. While the document has changes that are not saved, it is
// written every few seconds (atomically: a temporary file renamed over the target) to a
// recovery file, a plain scene file.
//
// Each modeler process owns its recovery file: recovery-<pid>-<start>.json in the state
// folder ($XDG_STATE_HOME/blot, else ~/.local/state/blot), or the one path given. While the
// process lives it holds an exclusive flock(2) on the companion file <recovery file>.lock,
// which holds its pid; the kernel drops the lock when the process ends, however it ends. A
// clean exit with nothing unsaved removes both files. So a recovery file whose lock is free
// is an orphan: its process crashed, was killed, or closed with unsaved work, and its work
// is offered at the next start. A live window's file is never an orphan.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "blot/blobtree/scene.h"

namespace blot::app::gui {

class Recovery {
 public:
  // An earlier process's recovery file. While listed, this process holds its lock, so no
  // other window offers it too.
  struct Orphan {
    std::string path;
    std::string when;  // its last autosave, local time ("2026-12-16 18:40:12")
    int pid = 0;       // the process that wrote it (0: unknown)
    int lockFd = -1;   // -1: the lock is this process's own (an explicit path)
  };

  // `explicitPath` empty: a file of this process's own in stateDir(); else that path.
  // Takes the lock and lists the orphans. Throws blot::Error when an explicit path is the
  // recovery file of a running process. A state folder that cannot be made is not an error
  // here: autosave reports it (the app keeps running without it).
  Recovery(std::string explicitPath, double intervalSeconds);
  ~Recovery();  // releases the locks; removes the own lock file when no work is left in it
  Recovery(const Recovery&) = delete;
  Recovery& operator=(const Recovery&) = delete;

  static std::string stateDir();
  const std::string& path() const { return path_; }
  bool explicitPath() const { return explicit_; }

  // Orphans still undecided, newest first.
  const std::vector<Orphan>& orphans() const { return orphans_; }
  // Reads orphan i (throws blot::Error with its location).
  blobtree::Scene load(std::size_t i) const;
  // Orphan i is discarded: removes the file and its lock.
  void discard(std::size_t i);
  // Orphan i was restored: its work is this process's now. Removes it, except when it is
  // this process's own explicit path (which autosave then overwrites).
  void restored(std::size_t i);
  // Orphan i cannot be read: renamed to <name>.corrupt-<n>.json beside it. Returns the new
  // path (empty if even the rename failed; then it stays in place).
  std::string keepCorrupt(std::size_t i);
  // Orphan i is left for a later start: its lock is released. An explicit path's own file
  // is renamed to <name>.kept-<n>.json so that autosave can go on; returns where it is.
  std::string keepForLater(std::size_t i);

  // Autosave is on for people and --stay sessions, off for batch runs that exit by themselves.
  void setEnabled(bool on) { enabled_ = on; }
  bool enabled() const { return enabled_; }
  // Autosave waits while an explicit path still holds an earlier session's undecided work.
  bool blocked() const;

  // Called every frame: writes `scene` when `revision` changed, `modified` is set and the
  // interval has passed since the last write (or `force`); removes the file when nothing is
  // unsaved. Returns an error message (empty on success or when nothing was due); `wrote`
  // tells whether the file was written.
  std::string tick(const blobtree::Scene& scene, std::uint64_t revision, bool modified, double nowSeconds,
                   bool force = false, bool* wrote = nullptr);
  // Removes this process's recovery file (a clean exit with nothing unsaved).
  void remove();

 private:
  std::string path_;
  bool explicit_ = false;
  int lockFd_ = -1;
  std::vector<Orphan> orphans_;
  double interval_;
  bool enabled_ = true;
  bool written_ = false;
  std::uint64_t savedRevision_ = 0;
  double lastWrite_ = -1e300;
};

}  // namespace blot::app::gui
