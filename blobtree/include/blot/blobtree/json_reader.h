// Typed reading of JSON values with errors at the value's location ("FILE:LINE:COL: what
// must be ..."); shared by the scene and stroke-file loaders.
#pragma once

#include <set>
#include <string>

#include "blot/blobtree/json.h"
#include "blot/blobtree/math.h"

namespace blot::json {

// Reads typed values out of JSON, reporting problems at the value's location.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const Value& at, const std::string& msg) const {
    throw Error(msg, FileLoc{file_, at.line, at.column});
  }

  void expectType(const Value& v, Type t, const std::string& what) const {
    if (v.type != t)
      fail(v, what + " must be " + std::string(json::typeName(t)) + ", not " +
                  std::string(json::typeName(v.type)));
  }

  double number(const Value& v, const std::string& what) const {
    expectType(v, Type::Number, what);
    return v.number;
  }

  blobtree::Vec3 vec3(const Value& v, const std::string& what) const {
    if (v.type != Type::Array || v.array.size() != 3)
      fail(v, what + " must be an array of 3 numbers [x, y, z]");
    return {number(v.array[0], what + "[0]"), number(v.array[1], what + "[1]"),
            number(v.array[2], what + "[2]")};
  }

  std::string str(const Value& v, const std::string& what) const {
    expectType(v, Type::String, what);
    return v.string;
  }

  // Reports the first key of `obj` not in `allowed`.
  void onlyKeys(const Value& obj, const std::set<std::string>& allowed, const std::string& what) const {
    for (const auto& [k, v] : obj.object) {
      if (allowed.count(k)) continue;
      std::string known;
      for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
      fail(v, "unknown key \"" + k + "\" in " + what + " (known keys: " + known + ")");
    }
  }

  const Value& require(const Value& obj, const char* key, const std::string& what) const {
    const Value* v = obj.find(key);
    if (!v) fail(obj, what + " is missing the required key \"" + key + "\"");
    return *v;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

}  // namespace blot::json
