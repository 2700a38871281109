#include "convert.h"

#include <cmath>

namespace blot::python {

json::Value toJson(py::handle obj, const std::string& what) {
  if (obj.is_none()) return json::Value{};
  // bool before int: Python's bool is an int.
  if (py::isinstance<py::bool_>(obj)) return json::Value::makeBool(obj.cast<bool>());
  auto number = [&](py::handle x) {
    const double v = py::float_(py::reinterpret_borrow<py::object>(x)).cast<double>();
    if (!std::isfinite(v)) throw py::value_error(what + " must be a finite number");
    return json::Value::makeNumber(v);
  };
  if (py::isinstance<py::int_>(obj) || py::isinstance<py::float_>(obj)) return number(obj);
  // NumPy arrays and scalars: their tolist() is nested lists or a Python scalar.
  if (py::hasattr(obj, "tolist") && !py::isinstance<py::str>(obj)) return toJson(obj.attr("tolist")(), what);
  if (py::isinstance<py::str>(obj)) return json::Value::makeString(obj.cast<std::string>());
  if (py::hasattr(obj, "_blot_json")) return toJson(obj.attr("_blot_json")(), what);
  if (py::isinstance<py::dict>(obj)) {
    json::Value o = json::Value::makeObject();
    for (auto [k, v] : py::reinterpret_borrow<py::dict>(obj)) {
      if (!py::isinstance<py::str>(k)) throw py::type_error(what + ": dictionary keys must be strings");
      const std::string key = k.cast<std::string>();
      o.set(key, toJson(v, what + "." + key));
    }
    return o;
  }
  if (py::isinstance<py::sequence>(obj) && !py::isinstance<py::bytes>(obj)) {
    json::Value a = json::Value::makeArray();
    std::size_t i = 0;
    for (py::handle x : obj) a.push(toJson(x, what + "[" + std::to_string(i++) + "]"));
    return a;
  }
  if (py::hasattr(obj, "__float__")) return number(obj);
  throw py::type_error(what + ": cannot use a " + std::string(py::str(obj.get_type().attr("__name__"))) +
                       " here (numbers, strings, booleans, lists, dicts or blot nodes)");
}

py::object fromJson(const json::Value& v) {
  switch (v.type) {
    case json::Type::Null: return py::none();
    case json::Type::Bool: return py::bool_(v.boolean);
    case json::Type::Number:
      if (v.number == std::floor(v.number) && std::abs(v.number) < 9007199254740992.0)
        return py::int_(static_cast<long long>(v.number));
      return py::float_(v.number);
    case json::Type::String: return py::str(v.string);
    case json::Type::Array: {
      py::list l;
      for (const auto& x : v.array) l.append(fromJson(x));
      return l;
    }
    case json::Type::Object: {
      py::dict d;
      for (const auto& [k, x] : v.object) d[py::str(k)] = fromJson(x);
      return d;
    }
  }
  return py::none();
}

}  // namespace blot::python
