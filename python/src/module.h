// The `blot` Python module (docs/python.md), defined once and used twice: as the extension
// module built for Debian's python3 (extension.cpp) and as a module embedded in the blot
// executable, which runs .py scene scripts (script.cpp).
#pragma once

#include <pybind11/pybind11.h>

#include <optional>

#include "blot/blobtree/scene.h"

namespace blot::python {

void defineModule(pybind11::module_& m);

// A copy of the C++ scene behind a blot.Scene object; nullopt for any other object.
std::optional<blobtree::Scene> sceneOfObject(pybind11::handle obj);

}  // namespace blot::python
