// Scene scripts: a .py file builds a scene through the `blot` module (docs/python.md) in an
// interpreter embedded in the blot executable. The script leaves its scene in a global named
// `scene` (a blot.Scene, or a node, which gets the default camera); `blot.frame` holds the
// frame number for animations.
#pragma once

#include <string>

#include "blot/blobtree/scene.h"

namespace blot::python {

struct ScriptOptions {
  int frame = 0;
};

// Whether a scene path names a script (ends in .py).
bool isScript(const std::string& path);

// Runs the script and returns its scene. A Python error is reported as blot::Error at the
// script's file and line ("scene.py:12: ValueError: ..."; syntax errors also with the
// column); so is a script that defines no `scene`. Not thread-safe (one interpreter).
blobtree::Scene runSceneScript(const std::string& path, const ScriptOptions& options = {});

// A scene file or a script: loadScene for .json, runSceneScript for .py.
blobtree::Scene loadSceneOrScript(const std::string& path, const ScriptOptions& options = {});

}  // namespace blot::python
