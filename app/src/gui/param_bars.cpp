// Parameter bars on the canvas: under the selection's handle, a bar for its size — an
// inflation's width, a sweep's length, a skeletal primitive's radius, a relief's laplacian
// and thickness — and, when it sits in a Ricci or bounded blend, one for the blend's strength
// (the exponent n, the angle). A selected relief detail (a bump, a crease) has its own bars
// at the canvas's foot: its signed value and its width. Dragging along a bar sets the value (one
// undo step per drag); the pointer's travel scales a size by e^(dx / 120 px), moves the
// blend's angle by 45 degrees per 160 px, and moves a signed value (a relief's f, q, p)
// linearly by max(|v|, 0.5) per 80 px, through zero: a bump becomes a dent, a ridge a valley.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "blot/blobtree/error.h"
#include "blot/blobtree/relief.h"
#include "blot/sketch/sketcher.h"
#include "modeler.h"

namespace blot::app::gui {

namespace {

constexpr double kBarHalfWidth = 80, kBarHalfHeight = 11;
constexpr double kBarY0 = 84, kBarDy = 28;  // the first bar's centre below the handle's; the next ones
constexpr double kGrowthPx = 120;           // a size doubles every 83 px (120 ln 2)
constexpr double kMaxTaper = 0.95;          // the tube's ends keep 5 % of its radius
constexpr double kSignedPx = 80;            // a signed value moves by max(|v|, 0.5) per 80 px
constexpr double kDetailFoot = 28;          // bars at the canvas's foot: their centres above it
constexpr double kDetailGap = 12;           // and the gap between them

// Parameters that take either sign (a relief's Laplacians): their bars move linearly.
bool isSigned(const std::string& k) { return k == "laplacian" || k == "f" || k == "q" || k == "p"; }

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

std::vector<Modeler::ParamBar> Modeler::atFoot(std::vector<ParamBar> bars, const Rect& canvas) {
  const double y = canvas.y1 - kDetailFoot, step = 2 * kBarHalfWidth + kDetailGap;
  double x = 0.5 * (canvas.x0 + canvas.x1) - 0.5 * step * double(bars.empty() ? 0 : bars.size() - 1);
  for (ParamBar& b : bars) b.box = {x - kBarHalfWidth, y - kBarHalfHeight, x + kBarHalfWidth, y + kBarHalfHeight}, x += step;
  return bars;
}

std::vector<Modeler::ParamBar> Modeler::paramBars() const {
  std::vector<ParamBar> bars;
  const blobtree::Tree& t = doc_.tree();
  // A selected relief detail: its value and width side by side at the foot of the canvas
  // (where the next detail stroke rarely starts: they show right after the stroke), while
  // its curve is drawn on the model.
  if (const auto d = tree_.detail(t)) {
    if (detailOnScreen().empty()) return bars;
    const blobtree::ReliefFeature& f = blobtree::reliefDetail(t, *d);
    for (const std::string_view k : {blobtree::detailValueKey(d->list), blobtree::detailWidthKey(d->list)}) {
      if (k.empty()) continue;
      ParamBar b{d->relief, std::string(k), k == blobtree::detailValueKey(d->list) ? f.value : f.width, Rect{}};
      b.max = isSigned(b.key) ? 100 : 1;
      b.detail = d;
      bars.push_back(std::move(b));
    }
    return atFoot(bars, canvasArea());
  }
  // Right after a blend stroke (its part selected, the handle kept out of the next stroke's
  // way): the blend's strength bar at the canvas's foot, from the sum blend (n = 1) towards
  // no blend (a large n: the union), live (ShapeShop's Fig. 8 extremes).
  if (blendBarFor_ != blobtree::kNoNode && t.contains(blendBarFor_) && tree_.selected() == blendBarFor_ &&
      handleHiddenFor_ == blendBarFor_) {
    const NodeId p = t.parentOf(blendBarFor_);
    const blobtree::NodeType pt = p == blobtree::kNoNode ? blobtree::NodeType::Union : t.node(p).type;
    if (pt == blobtree::NodeType::Blend || pt == blobtree::NodeType::Ricci) {
      bars.push_back({p, "n", pt == blobtree::NodeType::Ricci ? t.node(p).n : 1.0, Rect{}, pt == blobtree::NodeType::Blend});
    }
    return atFoot(bars, canvasArea());
  }
  std::optional<P2> h = handlePos();
  if (!h) return bars;
  const blobtree::Node& n = t.node(tree_.selected());
  // A cutter (a sweep subtracted by a difference) has a depth bar: its length, with its
  // front end (towards the viewer it was drawn from) held, so it cuts deeper or shallower
  // from the surface instead of growing at both ends.
  const NodeId up = t.parentOf(n.id);
  const bool cutter = n.type == blobtree::NodeType::Sweep && up != blobtree::kNoNode &&
                      t.node(up).type == blobtree::NodeType::Difference && t.node(up).children.front() != n.id;
  if (cutter) bars.push_back({n.id, "depth", n.length, Rect{}});
  else if (const char* k = sizeKey(n.type)) bars.push_back({n.id, k, 0, Rect{}});
  // A relief: its own f (signed: a bulge or a dent) and its thickness.
  if (n.type == blobtree::NodeType::Relief)
    bars.push_back({n.id, "laplacian", 0, Rect{}}), bars.push_back({n.id, "thickness", 0, Rect{}});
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
    if (!bars[i].toRicci && bars[i].key != "taper") {  // (a detail's bars returned above)
      const blobtree::ParamSpec& spec = *blobtree::findParam(bn.type, bars[i].key == "depth" ? "length" : bars[i].key);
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
  // A signed value moves linearly, through zero, at a rate that follows its size.
  if (isSigned(k)) return std::clamp(bar.value + dxPx * std::max(std::abs(bar.value), 0.5) / kSignedPx, -100.0, 100.0);
  // A detail's width (a rim band, a crease's half-width) scales within (0, 1].
  if (k == "band" || k == "gamma") return std::clamp(bar.value * std::exp(dxPx / kGrowthPx), 1e-3, 1.0);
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
    if (drag_.bar.detail) {
      doc_.changed(blobtree::setReliefDetail(doc_.history(), *drag_.bar.detail, drag_.bar.key, v).dirty);
    } else if (drag_.bar.key == "depth") {
      // The length changes and the sweep moves by half the change away from its front end
      // (its plane's normal points to the viewer it was drawn from).
      const blobtree::Vec3 ex = blobtree::normalize(n.plane_x);
      const blobtree::Vec3 ey = blobtree::normalize(n.plane_y - ex * blobtree::dot(n.plane_y, ex));
      const blobtree::Vec3 centre = n.center - blobtree::cross(ex, ey) * (0.5 * (v - n.length));
      blobtree::EditHistory& h = doc_.history();
      doc_.changed(h.setParam(drag_.bar.node, "length", v).dirty);
      doc_.changed(h.setParam(drag_.bar.node, "origin", centre).dirty);
    } else if (drag_.bar.key == "taper") {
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

namespace {

// Points of a relief's plane frame in window pixels: on its height field φ, or, for a refine
// profile (u, h) along `axis`, in its side plane; through the relief's transforms and its
// ancestors'. Empty under a twist, taper or bend, when its field cannot be solved, or when a
// point does not project.
std::vector<P2> reliefPointsOnScreen(const blobtree::Tree& t, NodeId id, const std::vector<blobtree::Vec2>& pts,
                                     const std::optional<blobtree::Vec2>& profileAxis, const view::ViewRays& rays) {
  const auto toWorld = sketch::localToWorld(t, id);  // where the relief now is
  if (!toWorld) return {};
  const blobtree::Node& n = t.node(id);
  // The relief's plane frame, orthonormal as its field makes it; heights along its normal.
  const blobtree::Vec3 ex = blobtree::normalize(n.plane_x);
  const blobtree::Vec3 ey = blobtree::normalize(n.plane_y - ex * blobtree::dot(n.plane_y, ex));
  const blobtree::Vec3 ez = blobtree::cross(ex, ey);
  std::shared_ptr<const blobtree::ReliefSurface> surf;
  try {
    if (!profileAxis) surf = blobtree::ReliefSurface::of(n);
  } catch (const Error&) {
    return {};
  }
  std::vector<P2> out;
  for (const blobtree::Vec2& q : pts) {
    const blobtree::Vec3 w = surf ? n.center + ex * q.x + ey * q.y + ez * surf->height(q)
                                  : n.center + blobtree::normalize(ex * profileAxis->x + ey * profileAxis->y) * q.x + ez * q.y;
    const blobtree::Vec2 s = rays.project(toWorld->apply(w));
    if (!std::isfinite(s.x) || !std::isfinite(s.y)) return {};
    out.push_back({s.x, s.y});
  }
  return out;
}

}  // namespace

std::vector<P2> Modeler::detailOnScreen() const {
  const blobtree::Tree& t = doc_.tree();
  const auto d = tree_.detail(t);
  if (!d) return {};
  const blobtree::ReliefFeature& f = blobtree::reliefDetail(t, *d);
  std::vector<P2> out = reliefPointsOnScreen(t, d->relief, f.points, d->list == "refine" ? std::optional(f.axis) : std::nullopt,
                                             view::ViewRays(view()));
  // Bumps are closed contours.
  if ((d->list == "soft_bumps" || d->list == "hard_bumps") && !out.empty()) out.push_back(out.front());
  return out;
}

void Modeler::drawBoundarySelection(ImDrawList* dl) const {
  // The selected boundary points (RegionSketch's purple selection, Liu et al., Fig. 5), on the relief.
  const auto sel = doc_.boundarySelection();
  if (!sel) return;
  for (const P2& q : reliefPointsOnScreen(doc_.tree(), sel->relief, sel->points, std::nullopt, view::ViewRays(view())))
    dl->AddCircleFilled(ImVec2(float(q.x), float(q.y)), 4.f, IM_COL32(150, 60, 200, 230));
}

void Modeler::drawDetail(ImDrawList* dl) const {
  const std::vector<P2> px = detailOnScreen();
  if (px.size() < 2) return;
  std::vector<ImVec2> pts;
  for (const P2& q : px) pts.emplace_back(float(q.x), float(q.y));
  dl->AddPolyline(pts.data(), int(pts.size()), IM_COL32(255, 255, 255, 200), 0, 5.f);
  dl->AddPolyline(pts.data(), int(pts.size()), IM_COL32(230, 120, 30, 255), 0, 2.5f);
}

std::string Modeler::selectedDetailHint() const {
  const auto d = tree_.detail(doc_.tree());
  if (!d) return {};
  std::string s = blobtree::detailLabel(*d) + " of relief #" + std::to_string(d->relief);
  if (!blobtree::detailValueKey(d->list).empty())
    s += ": drag its bars (" + std::string(blobtree::detailValueKey(d->list)) + " > 0 raises, < 0 sinks)";
  return s + "; Delete removes it.";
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
