// The scene file's pen-and-ink `style` object (docs/scene-format.md): every key optional,
// each checked for type and range with its location.
#include <cmath>

#include "blot/blobtree/json_reader.h"
#include "blot/npr/ink.h"

namespace blot::npr {

std::string toString(WidthBy w) {
  switch (w) {
    case WidthBy::None: return "none";
    case WidthBy::Depth: return "depth";
    case WidthBy::Tone: return "tone";
  }
  return "none";
}

WidthBy parseWidthBy(const std::string& s) {
  for (WidthBy w : {WidthBy::None, WidthBy::Depth, WidthBy::Tone})
    if (s == toString(w)) return w;
  throw Error("unknown width mode \"" + s + "\" (expected \"none\", \"depth\" or \"tone\")");
}

namespace {

struct StyleReader {
  const json::Reader& r;
  const json::Value& obj;

  const json::Value* get(const char* key) const { return obj.find(key); }
  std::string what(const char* key) const { return std::string("style.") + key; }

  void number(const char* key, double& out, double lo, double hi) const {
    const json::Value* v = get(key);
    if (!v) return;
    const double x = r.number(*v, what(key));
    if (!(x >= lo && x <= hi))
      r.fail(*v, what(key) + " must be in [" + num(lo) + ", " + num(hi) + "]");
    out = x;
  }
  void boolean(const char* key, bool& out) const {
    const json::Value* v = get(key);
    if (!v) return;
    r.expectType(*v, json::Type::Bool, what(key));
    out = v->boolean;
  }
  // A name parsed by `parse`, whose error message is reported at the value.
  template <class T, class F>
  void name(const char* key, T& out, F parse) const {
    const json::Value* v = get(key);
    if (!v) return;
    const std::string s = r.str(*v, what(key));
    try {
      out = parse(s);
    } catch (const Error& e) {
      r.fail(*v, what(key) + ": " + e.message());
    }
  }
  static std::string num(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", x);
    return b;
  }
};

}  // namespace

void applyStyle(const json::Value& style, InkOptions& o, const std::string& file) {
  if (style.isNull()) return;
  json::Reader r(file);
  r.expectType(style, json::Type::Object, "style");
  r.onlyKeys(style,
             {"stroke_width", "hatch_width", "stipple_size", "taper", "width_by", "width_range", "particles", "seed",
              "creases", "hatching", "hatch_direction", "hatch_measure", "hatch_length", "hatch_threshold",
              "cross_hatching", "stipples", "hidden_lines"},
             "style");
  const StyleReader s{r, style};
  InkOptions out = o;  // applied only when the whole style reads
  s.number("stroke_width", out.style.width, 0.01, 100);
  s.number("hatch_width", out.style.hatchWidth, 0.01, 10);
  s.number("stipple_size", out.style.stippleSize, 0.01, 20);
  s.number("taper", out.style.taper, 0, 0.5);
  s.name("width_by", out.style.widthBy, parseWidthBy);
  if (const json::Value* v = style.find("width_range")) {
    if (v->type != json::Type::Array || v->array.size() != 2)
      r.fail(*v, "style.width_range must be an array of 2 numbers [min, max]");
    const double lo = r.number(v->array[0], "style.width_range[0]"), hi = r.number(v->array[1], "style.width_range[1]");
    if (!(lo > 0 && hi >= lo && hi <= 20)) r.fail(*v, "style.width_range must satisfy 0 < min <= max <= 20");
    out.style.widthMin = lo, out.style.widthMax = hi;
  }
  if (const json::Value* v = style.find("particles")) {
    const double n = r.number(*v, "style.particles");
    if (!(n == 0 || (n >= double(kMinParticles) && n <= double(kMaxParticles))) || n != std::floor(n))
      r.fail(*v, "style.particles must be 0 or a whole number in [" + std::to_string(kMinParticles) + ", " +
                     std::to_string(kMaxParticles) + "]");
    out.particles = std::size_t(n);
  }
  if (const json::Value* v = style.find("seed")) {
    const double x = r.number(*v, "style.seed");
    if (!(x >= 0 && x <= 9007199254740992.0) || x != std::floor(x)) r.fail(*v, "style.seed must be a whole number >= 0");
    out.seed = std::uint64_t(x);
  }
  s.boolean("creases", out.creases);
  s.boolean("hatching", out.hatching);
  s.boolean("stipples", out.stipples);
  s.boolean("cross_hatching", out.hatchOptions.crossHatch);
  s.name("hatch_direction", out.hatchOptions.direction, parseHatchDirection);
  s.name("hatch_measure", out.hatchOptions.measure, parseHatchMeasure);
  s.number("hatch_length", out.hatchOptions.lengthPx, 1, 500);
  s.number("hatch_threshold", out.hatchOptions.threshold, 0, 1);
  s.name("hidden_lines", out.visibility.method, parseHiddenLineMethod);
  o = out;
}

}  // namespace blot::npr
