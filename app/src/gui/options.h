// The interactive modeler's command-line options (`blot [SCENE] [--replay ...]`), filled by
// app/src/commands.cpp and read by runModeler() (modeler.h).
#pragma once

#include <string>

namespace blot::app::gui {

struct ModelerOptions {
  std::string scene;         // scene file to open (empty: a new, empty scene)
  std::string record;        // --record: write the session (pointer events, UI actions) here
  std::string replay;        // --replay: play this session or stroke file, then exit
  std::string screenshot;    // --screenshot: the final frame as PNG
  std::string save;          // --save: the final scene (atomic)
  std::string headlessOut = "blot-out";  // --headless-out: folder of the no-display fallback
  std::string recoveryFile;  // --recovery-file (empty: this process's own file in the state folder, recovery.h)
  bool recover = false;      // --recover: restore the newest orphaned recovery file without asking
  bool stay = false;         // --stay: keep the window open after a replay
  double autosaveSeconds = 5;
  int width = 1280, height = 800;  // window size (a replayed session sets its own)
  int resolution = 128;      // mesh cells along the longest side of the model
  double scriptTimeout = 0;  // --timeout: seconds a .py scene script may run (0: no limit)

  // Batch mode: a replay or an output was asked for, so the app exits when they are done.
  bool batch() const { return !replay.empty() || !screenshot.empty() || !save.empty(); }
};

// Opens the modeler window, or without a display writes the scene's mesh, image and
// pen-and-ink drawing into `headlessOut`. Returns the process exit status.
int runModeler(const ModelerOptions& options);

}  // namespace blot::app::gui
