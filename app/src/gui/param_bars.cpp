// Parameter bars on the canvas (issue 7): under the selection's handle, a bar for its size —
// an inflation's width, a sweep's length, a skeletal primitive's radius — and, when it sits
// in a Ricci or bounded blend, one for the blend's strength (the exponent n, the angle).
// Dragging along a bar sets the value (one undo step per drag); the pointer's travel scales
// a size by e^(dx / 120 px) and moves the blend's angle by 45 degrees per 160 px.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "blot/blobtree/error.h"
#include "modeler.h"

namespace blot::app::gui {

namespace {

constexpr double kBarHalfWidth = 80, kBarHalfHeight = 11;
constexpr double kBarY0 = 84, kBarDy = 28;  // the first bar's centre below the handle's; the next ones
constexpr double kGrowthPx = 120;           // a size doubles every 83 px (120 ln 2)
constexpr double kMaxTaper = 0.95;          // the tube's ends keep 5 % of its radius

// A tube's taper: its end radii are radius (1 - taper). Without radii it is 0.
double tubeTaper(const blobtree::Node& n) {
  if (n.radii.empty() || !(n.radius > 0)) return 0;
  return std::clamp(1 - n.radii.front() / n.radius, 0.0, kMaxTaper);
}

// The radii of a tube tapered by `taper`: radius at its middle (by length along the centre
// line), radius (1 - taper) at both ends, linear in between: R(u) = radius (1 - taper |2u - 1|).
std::vector<double> taperedRadii(const blobtree::Node& n, double taper) {
  std::vector<double> arc(n.points.size(), 0.0);
  for (std::size_t i = 1; i < n.points.size(); ++i) arc[i] = arc[i - 1] + blobtree::length(n.points[i] - n.points[i - 1]);
  const double total = arc.back();
  std::vector<double> r(n.points.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double u = total > 0 ? arc[i] / total : 0.5;
    r[i] = n.radius * (1 - taper * std::abs(2 * u - 1));
  }
  return r;
}

// The size parameter of a node kind, or null.
const char* sizeKey(blobtree::NodeType t) {
  using T = blobtree::NodeType;
  switch (t) {
    case T::Inflation: return "width";
    case T::Sweep: return "length";
    case T::Point: case T::Segment: case T::Disc: case T::Ring: case T::Polyline: case T::Revolution: return "radius";
    default: return nullptr;
  }
}

}  // namespace

std::vector<Modeler::ParamBar> Modeler::paramBars() const {
  std::vector<ParamBar> bars;
  std::optional<P2> h = handlePos();
  if (!h) return bars;
  const blobtree::Tree& t = doc_.tree();
  const blobtree::Node& n = t.node(tree_.selected());
  if (const char* k = sizeKey(n.type)) bars.push_back({n.id, k, 0, Rect{}});
  // A tube tapers towards its ends (not a scene key: the bar sets its radii).
  if (n.type == blobtree::NodeType::Polyline) bars.push_back({n.id, "taper", tubeTaper(n), Rect{}});
  const NodeId p = t.parentOf(n.id);
  if (p != blobtree::kNoNode) {
    const blobtree::NodeType pt = t.node(p).type;
    if (pt == blobtree::NodeType::Ricci) bars.push_back({p, "n", 0, Rect{}});
    if (pt == blobtree::NodeType::BoundedBlend) bars.push_back({p, "angle", 0, Rect{}});
    // A plain blend has no strength of its own; its bar is a Ricci blend's n from 1 (the sum,
    // the same shape), and dragging it makes the blend a Ricci blend.
    if (pt == blobtree::NodeType::Blend) bars.push_back({p, "n", 1, Rect{}, true});
  }
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const blobtree::Node& bn = t.node(bars[i].node);
    if (!bars[i].toRicci && bars[i].key != "taper") {
      const blobtree::ParamSpec& spec = *blobtree::findParam(bn.type, bars[i].key);
      bars[i].value = std::get<double>(blobtree::getParam(bn, spec));
      bars[i].max = spec.max;
    }
    const double y = h->y + kBarY0 + kBarDy * double(i);
    bars[i].box = {h->x - kBarHalfWidth, y - kBarHalfHeight, h->x + kBarHalfWidth, y + kBarHalfHeight};
  }
  return bars;
}

double Modeler::barValue(const ParamBar& bar, double dxPx) {
  const std::string& k = bar.key;
  // The blend angle moves linearly (0 is a wide blend, 45 a union); the rest scale.
  if (k == "angle") return std::clamp(bar.value + dxPx * 45 / (2 * kBarHalfWidth), 0.0, 45.0);
  // The taper moves 0.5 per bar width (160 px), from 0 (a plain tube) to 0.95.
  if (k == "taper") return std::clamp(bar.value + dxPx * 0.5 / (2 * kBarHalfWidth), 0.0, kMaxTaper);
  // A size stops at its parameter's largest valid value (a long drag is not an error).
  const double v = std::min(bar.value * std::exp(dxPx / kGrowthPx), bar.max);
  if (k == "n") return std::clamp(v, 1.0, 64.0);
  if (k == "width") return std::clamp(v, 0.01, 100.0);
  return std::max(v, 1e-4);
}

void Modeler::dragBar(P2 p) {
  if (drag_.failed || !doc_.tree().contains(drag_.bar.node) || p.x == drag_.start.x) return;
  const double v = barValue(drag_.bar, p.x - drag_.start.x);
  // A plain blend's strength bar changes nothing until it asks for more than the sum.
  if (drag_.bar.toRicci && v <= 1) return;
  try {
    if (!drag_.open) doc_.history().beginGroup("parameter bar"), drag_.open = true;
    if (drag_.bar.toRicci) {
      // The blend becomes a Ricci blend at n = 1, in the same undo step as the drag.
      drag_.bar.node = changeType(doc_, drag_.bar.node, blobtree::NodeType::Ricci);
      drag_.bar.toRicci = false;
    }
    const blobtree::Node& n = doc_.tree().node(drag_.bar.node);
    if (drag_.bar.key == "taper") {
      // The taper sets the tube's radii (none at 0: the plain tube).
      const std::vector<double> radii = v > 0 ? taperedRadii(n, v) : std::vector<double>{};
      doc_.changed(doc_.history().setParam(drag_.bar.node, "radii", radii).dirty);
    } else if (drag_.bar.key == "radius" && n.type == blobtree::NodeType::Polyline && !n.radii.empty()) {
      // A tapered tube's radius bar scales all its radii with the radius.
      std::vector<double> radii = n.radii;
      for (double& r : radii) r *= v / n.radius;
      blobtree::EditHistory& h = doc_.history();
      doc_.changed(h.setParam(drag_.bar.node, "radius", v).dirty);
      doc_.changed(h.setParam(drag_.bar.node, "radii", radii).dirty);
    } else {
      doc_.changed(doc_.history().setParam(drag_.bar.node, drag_.bar.key, v).dirty);
    }
    drag_.moved = true;
  } catch (const Error& e) {
    abandonDrag(e);
  }
}

void Modeler::drawParamBars(ImDrawList* dl) const {
  for (const ParamBar& b : paramBars()) {
    const bool active = owner_ == Owner::Handle && drag_.part == HandlePart::Bar && drag_.bar.key == b.key;
    const ImU32 edge = active ? IM_COL32(230, 120, 30, 255) : IM_COL32(40, 90, 200, 235);
    const ImVec2 lo(float(b.box.x0), float(b.box.y0)), hi(float(b.box.x1), float(b.box.y1));
    dl->AddRectFilled(lo, hi, IM_COL32(255, 255, 255, 190), 4.f);
    dl->AddRect(lo, hi, edge, 4.f, 0, 2.f);
    // Arrows at the ends: drag left for less, right for more.
    const float my = 0.5f * (lo.y + hi.y);
    dl->AddTriangleFilled(ImVec2(lo.x + 4, my), ImVec2(lo.x + 11, my - 5), ImVec2(lo.x + 11, my + 5), edge);
    dl->AddTriangleFilled(ImVec2(hi.x - 4, my), ImVec2(hi.x - 11, my - 5), ImVec2(hi.x - 11, my + 5), edge);
    char label[64];
    std::snprintf(label, sizeof label, b.toRicci ? "%s %.3g (blend)" : b.key == "taper" ? "%s %.2f" : "%s %.3g", b.key.c_str(),
                  b.value);
    const ImVec2 ts = ImGui::CalcTextSize(label);
    dl->AddText(ImVec2(0.5f * (lo.x + hi.x) - 0.5f * ts.x, my - 0.5f * ts.y), IM_COL32(20, 30, 60, 255), label);
  }
}

}  // namespace blot::app::gui
