// The `blot` Python module (docs/python.md), defined once and used twice: as the extension
// module built for Debian's python3 (extension.cpp) and as a module embedded in the blot
// executable, which runs .py scene scripts (script.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace blot::python {

void defineModule(pybind11::module_& m);

}  // namespace blot::python
