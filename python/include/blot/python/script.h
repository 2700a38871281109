// Scene scripts: a .py file builds a scene through the `blot` module (docs/python.md) in an
// interpreter embedded in the blot executable. The script leaves its scene in a global named
// `scene` (a blot.Scene, or a node, which gets the default camera); `blot.frame` holds the
// frame number for animations.
#pragma once

#include <atomic>
#include <string>

#include "blot/blobtree/scene.h"

namespace blot::python {

struct ScriptOptions {
  int frame = 0;
  // Seconds the script may run; past them it is stopped with an error (0: no limit).
  double timeoutSeconds = 0;
  // Set (from any thread) to stop the script, e.g. the modeler's Cancel; may be null.
  const std::atomic<bool>* cancel = nullptr;
};

// Whether a scene path names a script (ends in .py).
bool isScript(const std::string& path);

// Runs the script and returns its scene. A Python error is reported as blot::Error at the
// script's file and line ("scene.py:12: ValueError: ..."; syntax errors also with the
// column); so is a script that defines no `scene`. A script stopped by its time limit or
// `cancel` is an error at the line it had reached ("... stopped: it ran past its time limit
// of 5 s"); Python code is stopped between bytecodes, so a long call into C (time.sleep, a
// big mesh) ends first. Thread-safe: any thread may run a script (the interpreter's GIL is
// not held between runs), one at a time per process (one interpreter): a second call waits
// for the first to end. Not to be called from Python code (it takes the GIL itself).
blobtree::Scene runSceneScript(const std::string& path, const ScriptOptions& options = {});

// A scene file or a script: loadScene for .json, runSceneScript for .py.
blobtree::Scene loadSceneOrScript(const std::string& path, const ScriptOptions& options = {});

}  // namespace blot::python
