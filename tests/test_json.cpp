// The JSON parser and writer (blobtree/src/json.cpp): number round trips, strings and
// escapes, duplicate keys, the depth limit, error locations and the rejected inputs.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <string>

#include "blot/blobtree/error.h"
#include "blot/blobtree/json.h"

using blot::Error;
namespace json = blot::json;

namespace {

// The blot::Error that parsing `text` throws; records a test failure (and returns nothing) if
// parsing succeeds or throws anything else.
std::optional<Error> parseError(std::string_view text, json::ParseOptions opt = {}) {
  try {
    json::parse(text, "t.json", opt);
  } catch (const Error& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a blot::Error: " << e.what();
    return std::nullopt;
  }
  ADD_FAILURE() << "parsed without an error: " << text.substr(0, 80);
  return std::nullopt;
}

// Parsing fails with a message containing `keyword` at line:column.
void expectError(std::string_view text, std::string_view keyword, int line, int column) {
  SCOPED_TRACE(std::string(text.substr(0, 80)));
  auto e = parseError(text);
  if (!e) return;
  EXPECT_NE(e->message().find(keyword), std::string::npos) << e->what();
  EXPECT_EQ(e->location().file, "t.json");
  EXPECT_EQ(e->location().line, line) << e->what();
  EXPECT_EQ(e->location().column, column) << e->what();
  std::string prefix = "t.json:" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  EXPECT_EQ(std::string(e->what()).rfind(prefix, 0), 0u) << e->what();
}

double roundTrip(double v) {
  json::Value x = json::parse(json::formatNumber(v), "n");
  EXPECT_EQ(x.type, json::Type::Number);
  return x.number;
}

// Significant digits of a number written by formatNumber ("-1.25e+30" -> 3).
int significantDigits(const std::string& s) {
  std::string digits;
  for (char c : s) {
    if (c == 'e' || c == 'E') break;
    if (c >= '0' && c <= '9') digits += c;
  }
  auto first = digits.find_first_not_of('0');
  if (first == std::string::npos) return 1;
  auto last = digits.find_last_not_of('0');
  return int(last - first + 1);
}

// The fewest significant digits %.*g needs to read back as exactly v.
int fewestDigits(double v) {
  for (int p = 1; p <= 17; ++p) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) return p;
  }
  return 17;
}

}  // namespace

// ---- numbers ---------------------------------------------------------------------------

TEST(Json, RandomDoublesRoundTripBitExactlyInShortestForm) {
  std::mt19937 rng(20240611u);
  int tested = 0;
  while (tested < 20000) {
    std::uint64_t bits = (std::uint64_t(rng()) << 32) | rng();
    double v = std::bit_cast<double>(bits);
    if (!std::isfinite(v) || v == 0) continue;
    ++tested;
    std::string s = json::formatNumber(v);
    double back = roundTrip(v);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(back), bits) << s;
    // Shortest: no more characters than the fewest digits that read back need (%g may pick
    // fixed notation, and large integers may print exactly, so compare lengths).
    char shortest[64];
    std::snprintf(shortest, sizeof shortest, "%.*g", fewestDigits(v), v);
    ASSERT_LE(s.size(), std::string(shortest).size()) << s << " is longer than " << shortest;
  }
}

TEST(Json, EverydayNumbersRoundTripAndStayShort) {
  std::mt19937 rng(7u);
  std::uniform_real_distribution<double> coord(-1000, 1000);
  for (int i = 0; i < 5000; ++i) {
    double v = coord(rng);
    EXPECT_EQ(roundTrip(v), v);
    double decimal = std::round(v * 1000) / 1000;  // three decimals, as people type them
    std::string s = json::formatNumber(decimal);
    EXPECT_EQ(roundTrip(decimal), decimal);
    EXPECT_LE(significantDigits(s), 7) << s;
  }
  EXPECT_EQ(json::formatNumber(0.1), "0.1");
  EXPECT_EQ(json::formatNumber(1.0), "1");
  EXPECT_EQ(json::formatNumber(-2.5), "-2.5");
  EXPECT_EQ(json::formatNumber(100.0), "100");
  EXPECT_EQ(json::formatNumber(0.0), "0");
  EXPECT_EQ(json::formatNumber(-0.0), "0");  // documented: -0 folds to 0
  EXPECT_EQ(json::formatNumber(0.1 + 0.2), "0.30000000000000004");
}

TEST(Json, ExtremeFiniteNumbersRoundTrip) {
  const double cases[] = {std::numeric_limits<double>::max(),
                          std::numeric_limits<double>::lowest(),
                          std::numeric_limits<double>::min(),         // smallest normal
                          std::numeric_limits<double>::denorm_min(),  // smallest subnormal
                          -std::numeric_limits<double>::denorm_min(),
                          std::nextafter(std::numeric_limits<double>::min(), 0.0),
                          9007199254740993.0,
                          1e21,
                          1e-7,
                          123456789012345678.0,
                          1.0 / 3.0};
  for (double v : cases) {
    std::string s = json::formatNumber(v);
    double back = roundTrip(v);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(v)) << s;
  }
}

TEST(Json, NumberGrammar) {
  EXPECT_EQ(json::parse("-0.5e+2", "t").number, -50.0);
  EXPECT_EQ(json::parse("1E3", "t").number, 1000.0);
  EXPECT_EQ(json::parse("0", "t").number, 0.0);
  EXPECT_EQ(json::parse("  42  \n", "t").number, 42.0);
  expectError("01", "after the end", 1, 2);
  expectError("[01]", "','", 1, 3);
  expectError("1.", "digits expected after '.'", 1, 1);
  expectError("[1, 2.e5]", "digits expected after '.'", 1, 5);
  expectError("1e", "exponent", 1, 1);
  expectError("1e+", "exponent", 1, 1);
  expectError("-", "malformed number", 1, 1);
  expectError("--1", "malformed number", 1, 1);
  expectError(".5", "expected a value", 1, 1);
  expectError("+1", "expected a value", 1, 1);
  expectError("0x10", "after the end", 1, 2);
}

TEST(Json, NonFiniteNumbersAreRejected) {
  expectError("1e999", "not finite", 1, 1);
  expectError("[0,\n -1e999]", "not finite", 2, 2);
  expectError("1" + std::string(400, '0'), "not finite", 1, 1);
  expectError("1.7976931348623159e308", "not finite", 1, 1);  // rounds past DBL_MAX
  // The message names the number so that it can be found in the file.
  auto e = parseError("{\"r\": 2e400}");
  ASSERT_TRUE(e);
  EXPECT_NE(e->message().find("2e400"), std::string::npos) << e->what();
}

TEST(Json, UnderflowReadsAsZero) {
  EXPECT_EQ(json::parse("1e-999", "t").number, 0.0);
  EXPECT_EQ(json::parse("-1E-400", "t").number, 0.0);
  // Underflow written without an exponent is still underflow, not "too large".
  EXPECT_EQ(json::parse("0." + std::string(400, '0') + "1", "t").number, 0.0);
  EXPECT_EQ(json::parse("-0.0000000000" + std::string(340, '0') + "25", "t").number, 0.0);
  // Huge mantissa digits with a very negative exponent are an ordinary number.
  EXPECT_EQ(json::parse("1" + std::string(400, '0') + "e-400", "t").number, 1.0);
  EXPECT_EQ(json::parse("5e-324", "t").number, std::numeric_limits<double>::denorm_min());
}

TEST(Json, NanAndInfinityLiteralsAreRejectedHelpfully) {
  expectError("NaN", "NaN and Infinity are not JSON numbers", 1, 1);
  expectError("{\"a\": NaN}", "NaN and Infinity are not JSON numbers", 1, 7);
  expectError("[1,\n  Infinity]", "NaN and Infinity are not JSON numbers", 2, 3);
  // What Python's json.dumps writes for -inf.
  expectError("[1, -Infinity]", "NaN and Infinity are not JSON numbers", 1, 5);
  expectError("-NaN", "NaN and Infinity are not JSON numbers", 1, 1);
}

// ---- strings ---------------------------------------------------------------------------

TEST(Json, StringEscapes) {
  json::Value v = json::parse(R"("q\" b\\ s\/ \b\f\n\r\t end")", "t");
  EXPECT_EQ(v.type, json::Type::String);
  EXPECT_EQ(v.string, "q\" b\\ s/ \b\f\n\r\t end");
  EXPECT_EQ(json::parse(R"("\u0041\u00e9\u20AC")", "t").string, "A\xC3\xA9\xE2\x82\xAC");
  EXPECT_EQ(json::parse(R"("a\u0000b")", "t").string, std::string("a\0b", 3));
  // Raw UTF-8 passes through.
  EXPECT_EQ(json::parse("\"caf\xC3\xA9\"", "t").string, "caf\xC3\xA9");
}

TEST(Json, SurrogatePairsDecodeToOneCodePoint) {
  EXPECT_EQ(json::parse(R"("\ud83d\ude00")", "t").string, "\xF0\x9F\x98\x80");  // U+1F600
  EXPECT_EQ(json::parse(R"("\uD834\uDD1E")", "t").string, "\xF0\x9D\x84\x9E");  // U+1D11E
  EXPECT_EQ(json::parse(R"("\udbff\udfff")", "t").string, "\xF4\x8F\xBF\xBF");  // U+10FFFF
  EXPECT_EQ(json::parse(R"("\ud800\udc00")", "t").string, "\xF0\x90\x80\x80");  // U+10000
  expectError(R"("\ud83d")", "unpaired surrogate", 1, 8);
  expectError(R"("\ud83dx")", "unpaired surrogate", 1, 8);
  expectError(R"("\ud83d\u0041")", "unpaired surrogate", 1, 14);
  expectError(R"("\ude00")", "unpaired surrogate", 1, 8);
}

TEST(Json, BadStrings) {
  expectError(R"(["abc)", "unterminated string", 1, 2);
  expectError("[\"ab\\", "unterminated string", 1, 2);
  expectError(R"("\x41")", "unknown escape \\x", 1, 4);
  expectError(R"("\u12G4")", "four hex digits", 1, 6);
  expectError("\"a\nb\"", "control character", 1, 3);
  expectError("\"a\tb\"", "control character", 1, 3);
  expectError(R"({"a": 1, b: 2})", "key string", 1, 10);
}

TEST(Json, WrittenStringsReadBack) {
  std::string all;
  for (int c = 1; c < 128; ++c) all += char(c);
  all += std::string("\0", 1) + "\xC3\xA9\xF0\x9F\x98\x80";
  json::Value v = json::Value::makeString(all);
  std::string text = json::write(v);
  EXPECT_EQ(text.find('\n'), text.size() - 1) << "raw newline inside the string";
  json::Value back = json::parse(text, "t");
  EXPECT_EQ(back.string, all);
}

// ---- structure -------------------------------------------------------------------------

TEST(Json, DuplicateKeysAreRejected) {
  expectError("{\n  \"a\": 1,\n  \"a\": 2\n}", "duplicate key \"a\"", 3, 3);
  expectError(R"({"x": {"k": 1, "k": [1]}})", "duplicate key \"k\"", 1, 16);
  // The same key in different objects is fine; escapes are compared decoded.
  EXPECT_NO_THROW(json::parse(R"({"a": {"a": 1}, "b": {"a": 2}})", "t"));
  expectError(R"({"ab": 1, "a\u0062": 2})", "duplicate key \"ab\"", 1, 11);
}

TEST(Json, ObjectsKeepFileOrderAndLocations) {
  json::Value v = json::parse("{\"z\": 1,\n \"a\": [true,\n   null, \"s\"], \"m\": {}}", "t");
  ASSERT_EQ(v.type, json::Type::Object);
  ASSERT_EQ(v.object.size(), 3u);
  EXPECT_EQ(v.object[0].first, "z");
  EXPECT_EQ(v.object[1].first, "a");
  EXPECT_EQ(v.object[2].first, "m");
  EXPECT_EQ(v.line, 1);
  EXPECT_EQ(v.column, 1);
  const json::Value* a = v.find("a");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->line, 2);
  EXPECT_EQ(a->column, 7);
  ASSERT_EQ(a->array.size(), 3u);
  EXPECT_TRUE(a->array[0].boolean);
  EXPECT_EQ(a->array[1].type, json::Type::Null);
  EXPECT_EQ(a->array[1].line, 3);
  EXPECT_EQ(a->array[1].column, 4);
  EXPECT_EQ(a->array[2].column, 10);
  EXPECT_EQ(v.find("nope"), nullptr);
}

TEST(Json, WriteThenParseIsIdentity) {
  const char* doc = R"({"format": "x", "n": [1, 2.5, -3e-9, 1e+300], "nested": {"a": [[1, 2], [], {}],
    "t": true, "f": false, "z": null, "s": "line\nbreak \"q\""},
    "long": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10], "objs": [{"a": 1}, {"b": [0.1]}]})";
  json::Value v = json::parse(doc, "t");
  std::string text = json::write(v);
  json::Value back = json::parse(text, "t");
  EXPECT_TRUE(back == v) << text;
  EXPECT_EQ(json::write(back), text);  // stable
  // Structural equality ignores locations but not content.
  json::Value other = back;
  auto& nested = other.object[2].second;
  ASSERT_EQ(other.object[2].first, "nested");
  nested.set("t", json::Value::makeBool(false));
  EXPECT_FALSE(other == v);
  nested.set("t", json::Value::makeBool(true));
  EXPECT_TRUE(other == v);
  nested.set("extra", json::Value());
  EXPECT_FALSE(other == v);
}

TEST(Json, SetReplacesAndAppends) {
  json::Value o = json::Value::makeObject();
  o.set("a", json::Value::makeNumber(1));
  o.set("b", json::Value::makeNumber(2));
  o.set("a", json::Value::makeNumber(3));
  ASSERT_EQ(o.object.size(), 2u);
  EXPECT_EQ(o.object[0].first, "a");
  EXPECT_EQ(o.find("a")->number, 3);
}

TEST(Json, DepthLimitIsExact) {
  auto nested = [](int levels) { return std::string(levels, '[') + std::string(levels, ']'); };
  EXPECT_NO_THROW(json::parse(nested(1024), "t"));
  expectError(nested(1025), "nesting is deeper than 1024 levels", 1, 1025);
  json::ParseOptions three;
  three.maxDepth = 3;
  EXPECT_NO_THROW(json::parse(R"({"a": {"b": [1]}})", "t", three));
  auto e = parseError(R"({"a": {"b": [[1]]}})", three);
  ASSERT_TRUE(e);
  EXPECT_NE(e->message().find("deeper than 3"), std::string::npos) << e->what();
  EXPECT_EQ(e->location().column, 14);
}

TEST(Json, VeryDeepDocumentsFailFastWithoutOverflowingTheStack) {
  // 1,000,000 open brackets (and objects): the limit stops the descent long before the stack.
  expectError(std::string(1000000, '['), "nesting is deeper", 1, 1025);
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += "{\"a\":";
  expectError(objects, "nesting is deeper", 1, 1 + 5 * 1024);
}

// ---- rejected documents ----------------------------------------------------------------

TEST(Json, TrailingGarbageIsRejected) {
  expectError("{} x", "unexpected text after the end of the document", 1, 4);
  expectError("[1]]", "unexpected text after the end of the document", 1, 4);
  expectError("1 2", "unexpected text after the end of the document", 1, 3);
  expectError("{}\n\n  {}", "unexpected text after the end of the document", 3, 3);
  expectError("nulll", "unexpected text after the end of the document", 1, 5);
  expectError("[true,]", "expected a value", 1, 7);
  expectError(R"({"a": 1,})", "key string", 1, 9);
}

TEST(Json, TruncatedDocumentsAreRejected) {
  expectError("", "unexpected end of file", 1, 1);
  expectError("  \n  ", "unexpected end of file", 2, 3);
  expectError(R"({"a": [1, 2)", "unexpected end of file", 1, 12);
  expectError("{\"a\":\n", "unexpected end of file", 2, 1);
  expectError(R"({"a")", "unexpected end of file", 1, 5);
  expectError(R"({"a": 1,)", "unexpected end of file", 1, 9);
  // Every proper prefix of a document is an error (never a crash, never a success).
  std::string doc = R"({"k": [1.5e3, -2, "s\u00e9\n", true, false, null, {"x": {}}], "t": "end"})";
  ASSERT_NO_THROW(json::parse(doc, "t"));
  for (std::size_t n = 0; n < doc.size(); ++n) {
    SCOPED_TRACE(doc.substr(0, n));
    EXPECT_THROW(json::parse(doc.substr(0, n), "t"), Error);
  }
}

TEST(Json, ColumnsCountCodePointsAndTabs) {
  // é is two bytes but one column; a tab is one column.
  expectError("[\"\xC3\xA9\", x]", "expected a value", 1, 7);
  expectError("[\n\t1e999]", "not finite", 2, 2);
  expectError("{\r\n  \"a\": nope}", "expected a value", 2, 8);
}
