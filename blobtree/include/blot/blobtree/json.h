// A small JSON document model that remembers where each value came from (line and column),
// so that scene and stroke files can report errors at their location. Parsing is iterative
// in the input size, limits nesting depth, rejects duplicate keys, and turns numbers that
// overflow to infinity into errors. Writing prints numbers in their shortest round-trip form.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "blot/blobtree/error.h"

namespace blot::json {

enum class Type { Null, Bool, Number, String, Array, Object };
std::string_view typeName(Type t);

struct Value {
  Type type = Type::Null;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<Value> array;
  std::vector<std::pair<std::string, Value>> object;  // in file order, keys unique
  int line = 0, column = 0;                           // where the value starts (1-based)

  Value() = default;
  static Value makeNumber(double v) { Value x; x.type = Type::Number; x.number = v; return x; }
  static Value makeString(std::string s) { Value x; x.type = Type::String; x.string = std::move(s); return x; }
  static Value makeBool(bool b) { Value x; x.type = Type::Bool; x.boolean = b; return x; }
  static Value makeArray() { Value x; x.type = Type::Array; return x; }
  static Value makeObject() { Value x; x.type = Type::Object; return x; }

  bool isNull() const { return type == Type::Null; }
  const Value* find(std::string_view key) const;  // objects only; nullptr when absent
  Value& set(std::string key, Value v);           // objects: append or replace
  Value& push(Value v) { array.push_back(std::move(v)); return array.back(); }
  bool operator==(const Value& o) const;          // structural, ignores locations
};

struct ParseOptions {
  int maxDepth = 1024;
};

// Parses a whole document; `file` is used in error locations. Throws blot::Error.
Value parse(std::string_view text, const std::string& file, ParseOptions opt = {});

// Serialises with two-space indentation; short arrays of numbers stay on one line.
std::string write(const Value& v);

// The shortest decimal text that reads back as exactly v.
std::string formatNumber(double v);

}  // namespace blot::json
