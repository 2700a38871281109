#include "blot/blobtree/json.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>

namespace blot::json {

std::string_view typeName(Type t) {
  switch (t) {
    case Type::Null: return "null";
    case Type::Bool: return "a boolean";
    case Type::Number: return "a number";
    case Type::String: return "a string";
    case Type::Array: return "an array";
    case Type::Object: return "an object";
  }
  return "?";
}

const Value* Value::find(std::string_view key) const {
  for (const auto& [k, v] : object)
    if (k == key) return &v;
  return nullptr;
}

Value& Value::set(std::string key, Value v) {
  for (auto& [k, x] : object)
    if (k == key) return x = std::move(v);
  object.emplace_back(std::move(key), std::move(v));
  return object.back().second;
}

bool Value::operator==(const Value& o) const {
  if (type != o.type) return false;
  switch (type) {
    case Type::Null: return true;
    case Type::Bool: return boolean == o.boolean;
    case Type::Number: return number == o.number;
    case Type::String: return string == o.string;
    case Type::Array: return array == o.array;
    case Type::Object: return object == o.object;
  }
  return false;
}

namespace {

class Parser {
 public:
  Parser(std::string_view text, const std::string& file, ParseOptions opt)
      : s_(text), file_(file), opt_(opt) {}

  Value document() {
    skipSpace();
    Value v = value(0);
    skipSpace();
    if (pos_ < s_.size()) fail("unexpected text after the end of the document");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& msg) { fail(msg, line_, col_); }
  [[noreturn]] void fail(const std::string& msg, int line, int col) {
    throw Error(msg, FileLoc{file_, line, col});
  }

  bool atEnd() const { return pos_ >= s_.size(); }
  char peek() const { return atEnd() ? '\0' : s_[pos_]; }
  void advance() {
    if (s_[pos_] == '\n') ++line_, col_ = 1;
    else if ((static_cast<unsigned char>(s_[pos_]) & 0xC0) != 0x80) ++col_;  // count code points
    ++pos_;
  }
  void skipSpace() {
    while (!atEnd()) {
      char c = s_[pos_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') advance();
      else break;
    }
  }
  void expectChar(char c, const char* what) {
    if (peek() != c) {
      if (atEnd()) fail(std::string("unexpected end of file: expected ") + what);
      fail(std::string("expected ") + what);
    }
    advance();
  }

  Value value(int depth) {
    if (atEnd()) fail("unexpected end of file: expected a value");
    Value v;
    v.line = line_, v.column = col_;
    char c = peek();
    // `depth` objects and arrays enclose this value; it may open at most one more level.
    if ((c == '{' || c == '[') && depth >= opt_.maxDepth)
      fail("nesting is deeper than " + std::to_string(opt_.maxDepth) + " levels");
    if (c == '{') {
      v.type = Type::Object;
      advance();
      skipSpace();
      if (peek() == '}') { advance(); return v; }
      for (;;) {
        skipSpace();
        int kl = line_, kc = col_;
        if (peek() != '"') {
          if (atEnd()) fail("unexpected end of file: expected a key string");
          fail("expected a key string");
        }
        std::string key = string();
        for (const auto& [k, x] : v.object)
          if (k == key) fail("duplicate key \"" + key + "\"", kl, kc);
        skipSpace();
        expectChar(':', "':' after the key");
        skipSpace();
        Value item = value(depth + 1);
        v.object.emplace_back(std::move(key), std::move(item));
        skipSpace();
        if (peek() == ',') { advance(); continue; }
        expectChar('}', "',' or '}' in the object");
        return v;
      }
    }
    if (c == '[') {
      v.type = Type::Array;
      advance();
      skipSpace();
      if (peek() == ']') { advance(); return v; }
      for (;;) {
        skipSpace();
        v.array.push_back(value(depth + 1));
        skipSpace();
        if (peek() == ',') { advance(); continue; }
        expectChar(']', "',' or ']' in the array");
        return v;
      }
    }
    if (c == '"') {
      v.type = Type::String;
      v.string = string();
      return v;
    }
    if (c == '-' || (c >= '0' && c <= '9')) {
      v.type = Type::Number;
      v.number = number();
      return v;
    }
    if (word("true")) { v.type = Type::Bool; v.boolean = true; return v; }
    if (word("false")) { v.type = Type::Bool; return v; }
    if (word("null")) return v;
    if (word("NaN") || word("Infinity"))
      fail("NaN and Infinity are not JSON numbers; write a finite number", v.line, v.column);
    fail("expected a value (object, array, string, number, true, false or null)");
  }

  bool word(const char* w) {
    std::size_t n = std::strlen(w);
    if (s_.substr(pos_, n) != w) return false;
    for (std::size_t i = 0; i < n; ++i) advance();
    return true;
  }

  double number() {
    int l = line_, c = col_;
    std::size_t start = pos_;
    // Check the JSON grammar: -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?
    auto digits = [&] {
      std::size_t n = 0;
      while (!atEnd() && peek() >= '0' && peek() <= '9') advance(), ++n;
      return n;
    };
    if (peek() == '-') {
      advance();
      if (peek() == 'I' || peek() == 'N')
        fail("NaN and Infinity are not JSON numbers; write a finite number", l, c);
    }
    if (peek() == '0') advance();
    else if (digits() == 0) fail("malformed number", l, c);
    if (peek() == '.') {
      advance();
      if (digits() == 0) fail("malformed number: digits expected after '.'", l, c);
    }
    if (peek() == 'e' || peek() == 'E') {
      advance();
      if (peek() == '+' || peek() == '-') advance();
      if (digits() == 0) fail("malformed number: digits expected in the exponent", l, c);
    }
    double v = 0;
    auto r = std::from_chars(s_.data() + start, s_.data() + pos_, v);
    if (r.ec == std::errc::result_out_of_range) {
      // Underflow reads as 0; overflow would be infinite, which no parameter accepts.
      // (from_chars leaves v unchanged here, so tell them apart by the decimal exponent.)
      std::string_view text = s_.substr(start, pos_ - start);
      if (decimalExponent(text) >= 0)
        fail("number " + std::string(text) + " is too large (not finite)", l, c);
      v = 0;
    } else if (r.ec != std::errc()) {
      fail("malformed number", l, c);
    }
    if (!std::isfinite(v)) fail("number is not finite", l, c);
    return v;
  }

  // The power of ten of the first significant digit of a well-formed JSON number with a
  // non-zero digit ("1.5e3" -> 3, "0.001" -> -3), saturating far outside the double range.
  static long decimalExponent(std::string_view t) {
    std::size_t i = 0;
    if (i < t.size() && t[i] == '-') ++i;
    long intDigits = 0, leadingZeros = 0;
    bool seenNonZero = false, fraction = false;
    for (; i < t.size() && t[i] != 'e' && t[i] != 'E'; ++i) {
      if (t[i] == '.') { fraction = true; continue; }
      if (!fraction) ++intDigits;
      if (!seenNonZero) {
        if (t[i] != '0') seenNonZero = true;
        else ++leadingZeros;
      }
    }
    long exp = 0, sign = 1;
    if (i < t.size()) {
      ++i;
      if (i < t.size() && (t[i] == '+' || t[i] == '-')) sign = t[i++] == '-' ? -1 : 1;
      for (; i < t.size(); ++i) exp = std::min(exp * 10 + (t[i] - '0'), 1000000000L);
    }
    long digitsExp = std::clamp(intDigits - leadingZeros - 1, -1000000000L, 1000000000L);
    return digitsExp + sign * exp;
  }

  static void appendUtf8(std::string& out, unsigned cp) {
    if (cp < 0x80) out += char(cp);
    else if (cp < 0x800) out += char(0xC0 | (cp >> 6)), out += char(0x80 | (cp & 0x3F));
    else if (cp < 0x10000)
      out += char(0xE0 | (cp >> 12)), out += char(0x80 | ((cp >> 6) & 0x3F)), out += char(0x80 | (cp & 0x3F));
    else
      out += char(0xF0 | (cp >> 18)), out += char(0x80 | ((cp >> 12) & 0x3F)),
          out += char(0x80 | ((cp >> 6) & 0x3F)), out += char(0x80 | (cp & 0x3F));
  }

  unsigned hex4() {
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) {
      char c = peek();
      unsigned d;
      if (c >= '0' && c <= '9') d = unsigned(c - '0');
      else if (c >= 'a' && c <= 'f') d = unsigned(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F') d = unsigned(c - 'A' + 10);
      else fail("bad \\u escape: four hex digits expected");
      v = v * 16 + d;
      advance();
    }
    return v;
  }

  std::string string() {
    int l = line_, c = col_;
    advance();  // opening quote
    std::string out;
    for (;;) {
      if (atEnd()) fail("unterminated string", l, c);
      char ch = peek();
      if (ch == '"') { advance(); return out; }
      if (static_cast<unsigned char>(ch) < 0x20) fail("control character in a string");
      if (static_cast<unsigned char>(ch) >= 0x80) {
        utf8Sequence(out);
        continue;
      }
      if (ch != '\\') { out += ch; advance(); continue; }
      advance();
      char e = peek();
      if (atEnd()) fail("unterminated string", l, c);
      advance();
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          unsigned cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00) {
            // A surrogate pair encodes one code point above U+FFFF.
            if (peek() != '\\') fail("unpaired surrogate in \\u escape");
            advance();
            if (peek() != 'u') fail("unpaired surrogate in \\u escape");
            advance();
            unsigned lo = hex4();
            if (lo < 0xDC00 || lo >= 0xE000) fail("unpaired surrogate in \\u escape");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp < 0xE000) {
            fail("unpaired surrogate in \\u escape");
          }
          appendUtf8(out, cp);
          break;
        }
        default: fail(std::string("unknown escape \\") + e);
      }
    }
  }

  // One UTF-8 encoded character of a string, copied to `out`. JSON text is UTF-8 (RFC 8259):
  // stray continuation bytes, overlong forms, surrogates and code points past U+10FFFF are
  // errors at the byte where they start.
  void utf8Sequence(std::string& out) {
    const auto lead = static_cast<unsigned char>(peek());
    int extra = lead >= 0xF0 && lead <= 0xF4 ? 3 : lead >= 0xE0 ? (lead <= 0xEF ? 2 : -1) : lead >= 0xC2 ? 1 : -1;
    if (extra < 0) fail("invalid UTF-8 in a string (byte 0x" + hexByte(lead) + ")");
    if (s_.size() - pos_ < std::size_t(extra) + 1) fail("invalid UTF-8 in a string (a cut-off character)");
    unsigned cp = lead & (0x3Fu >> extra);
    for (int k = 1; k <= extra; ++k) {
      const auto b = static_cast<unsigned char>(s_[pos_ + std::size_t(k)]);
      if ((b & 0xC0) != 0x80) fail("invalid UTF-8 in a string (byte 0x" + hexByte(b) + " where a continuation byte belongs)");
      cp = (cp << 6) | (b & 0x3Fu);
    }
    static constexpr unsigned kMinOf[4] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMinOf[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp < 0xE000))
      fail("invalid UTF-8 in a string (an overlong form, a surrogate or a code point past U+10FFFF)");
    out.append(s_.substr(pos_, std::size_t(extra) + 1));
    for (int k = 0; k <= extra; ++k) advance();
  }
  static std::string hexByte(unsigned b) {
    char buf[3];
    std::snprintf(buf, sizeof buf, "%02X", b & 0xFFu);
    return buf;
  }

  std::string_view s_;
  const std::string& file_;
  ParseOptions opt_;
  std::size_t pos_ = 0;
  int line_ = 1, col_ = 1;
};

void writeString(std::string& out, const std::string& s) {
  out += '"';
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

bool isFlat(const Value& v) {
  if (v.type != Type::Array || v.array.size() > 8) return false;
  for (const auto& x : v.array)
    if (x.type != Type::Number) return false;
  return true;
}

void writeValue(std::string& out, const Value& v, int indent) {
  auto newline = [&](int ind) { out += '\n'; out.append(std::size_t(ind) * 2, ' '); };
  switch (v.type) {
    case Type::Null: out += "null"; break;
    case Type::Bool: out += v.boolean ? "true" : "false"; break;
    case Type::Number: out += formatNumber(v.number); break;
    case Type::String: writeString(out, v.string); break;
    case Type::Array:
      if (v.array.empty()) { out += "[]"; break; }
      if (isFlat(v)) {
        out += '[';
        for (std::size_t i = 0; i < v.array.size(); ++i) {
          if (i) out += ", ";
          writeValue(out, v.array[i], indent);
        }
        out += ']';
        break;
      }
      out += '[';
      for (std::size_t i = 0; i < v.array.size(); ++i) {
        if (i) out += ',';
        newline(indent + 1);
        writeValue(out, v.array[i], indent + 1);
      }
      newline(indent);
      out += ']';
      break;
    case Type::Object:
      if (v.object.empty()) { out += "{}"; break; }
      out += '{';
      for (std::size_t i = 0; i < v.object.size(); ++i) {
        if (i) out += ',';
        newline(indent + 1);
        writeString(out, v.object[i].first);
        out += ": ";
        writeValue(out, v.object[i].second, indent + 1);
      }
      newline(indent);
      out += '}';
      break;
  }
}

}  // namespace

Value parse(std::string_view text, const std::string& file, ParseOptions opt) {
  return Parser(text, file, opt).document();
}

std::string write(const Value& v) {
  std::string out;
  writeValue(out, v, 0);
  out += '\n';
  return out;
}

std::string formatNumber(double v) {
  if (v == 0) return "0";  // also folds -0
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace blot::json
