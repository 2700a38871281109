// Python objects <-> the JSON document model of scene files. The Python interface builds
// nodes as JSON objects, so a script's scene is checked by the same loader, with the same
// messages, as a scene file.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "blot/blobtree/json.h"

namespace blot::python {

namespace py = pybind11;

// None, bool, int, float, str, sequences (lists, tuples, NumPy arrays), dicts with string
// keys, and objects with a `_blot_json()` method (nodes, cameras). Throws py::type_error for
// anything else, or py::value_error for non-finite numbers, naming `what`.
json::Value toJson(py::handle obj, const std::string& what);
py::object fromJson(const json::Value& v);

}  // namespace blot::python
