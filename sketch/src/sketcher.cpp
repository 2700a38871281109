#include "blot/sketch/sketcher.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

#include "blot/blobtree/error.h"
#include "blot/blobtree/program.h"
#include "blot/view/surface_query.h"
#include "join_under.h"
#include "plane_frame.h"

namespace blot::sketch {

namespace {

using blobtree::EditHistory;
using blobtree::Node;
using blobtree::NodeId;
using blobtree::NodeType;
using blobtree::Program;
using blobtree::Tree;
using blobtree::kNoNode;

using detail::hitPlane;
using detail::PlaneFrame;
using detail::roundCurve;

// Rays cast per stroke for placement: the bounding-box centre and up to this many samples.
constexpr std::size_t kPlacementRays = 48;

// The filtered stroke as window pixels (the filter's sketch frame is y-up).
std::vector<Vec2> windowPoints(const FilteredStroke& f) {
  std::vector<Vec2> out;
  out.reserve(f.points.size());
  for (const auto& p : f.points) out.push_back({p.x, -p.y});
  return out;
}

}  // namespace

Sketcher::Sketcher(EditHistory& history, const View& view, SketchOptions options)
    : history_(history), rays_(view), options_(options) {}

SketchResult Sketcher::apply(const SketchStroke& stroke, std::size_t index) {
  history_.beginGroup(std::string(actionName(stroke.action)));
  try {
    SketchResult r = run(stroke, index);
    r.dirty = history_.endGroup().dirty;
    return r;
  } catch (const Error& e) {
    // A failed edit, or a nested group's cancel, may have ended the group already.
    try {
      history_.cancelGroup();
    } catch (const Error&) {
    }
    // Name the stroke and point at it in the file.
    std::string msg = e.message();
    const std::string label = "stroke " + std::to_string(index);
    if (msg.rfind(label, 0) != 0) msg = label + " (" + std::string(actionName(stroke.action)) + "): " + msg;
    throw Error(msg, stroke.where);
  }
}

SketchResult Sketcher::run(const SketchStroke& s, std::size_t index) {
  if (s.camera) {
    View v = rays_.view();
    v.camera = *s.camera;
    rays_ = ViewRays(v);
  }
  // 1. Filter: resample, smooth, close, orient; a sketch primitive needs a simple closed
  //    contour.
  FilteredStroke f = filterStroke(s.points, {}, index);
  if (s.action == Action::SelectBoundary) {
    requireClosedContour(f, index);
    return selectBoundary(windowPoints(f));
  }
  if (s.action == Action::Align) return align(windowPoints(f));
  if (s.action == Action::Oversketch) return oversketch(s);
  if (s.action == Action::Surface) return surfaceStroke(s, index);
  if (s.action == Action::Axis) return redrawAxis(s);
  if (s.action == Action::Erase) return erase(s);
  if (s.action == Action::SoftBump || s.action == Action::HardBump || s.action == Action::FeatureLine ||
      s.action == Action::Refine)
    return reliefDetail(s, index, f);
  if (s.action == Action::PatchStroke) return patchStroke(s, f);
  if (s.action == Action::ReliefBoundary && !f.closed) return boundaryPiece(s, index);
  requireClosedContour(f, index);
  const std::vector<Vec2> px = windowPoints(f);
  Box2 pb;
  for (const auto& p : px) pb.extend(p);
  const Vec2 centrePx = pb.center();
  const Tree& tree = history_.tree();
  SketchResult result;

  // 2. A further contour of the previous primitive: the stroke goes into that node's plane.
  if (s.action == Action::Contour) {
    if (last_ == kNoNode || !tree.contains(last_))
      throw Error("a contour stroke adds a hole or piece to the previous stroke's primitive, "
                  "and there is none; draw the outer contour first");
    blobtree::Contours curve = tree.node(last_).curve;
    curve.push_back(ontoPlaneOf(tree, last_, px, "the previous primitive"));
    roundCurve(curve);
    result.primitive = history_.setParam(last_, "curve", curve).id;
    return result;
  }
  // 2b. A boundary curve that overlaps the current relief is another contour of it (a hole
  // inside it, or a piece beside it); one elsewhere, or when the current relief cannot take a
  // contour (moved, warped, or edge-on to this view), starts a new relief (below); so does one
  // drawn on a drawing board, which takes the board's plane.
  std::optional<std::vector<Vec2>> reliefContour;
  if (s.action == Action::ReliefBoundary && !s.board && relief_ != kNoNode && tree.contains(relief_)) {
    try {
      reliefContour = ontoPlaneOf(tree, relief_, px, "the current relief");
    } catch (const Error&) {
    }
  }
  if (reliefContour) {
    const Node& rn = tree.node(relief_);
    std::vector<Vec2> contour = std::move(*reliefContour);
    Box2 rb, sb;
    for (const auto& c : rn.curve)
      for (const auto& p : c) rb.extend(p);
    for (const auto& p : contour) sb.extend(p);
    if (rb.lo.x <= sb.hi.x && sb.lo.x <= rb.hi.x && rb.lo.y <= sb.hi.y && sb.lo.y <= rb.hi.y) {
      blobtree::Contours curve = rn.curve;
      curve.push_back(std::move(contour));
      roundCurve(curve);
      result.primitive = history_.setParam(relief_, "curve", curve).id;
      last_ = relief_;
      return result;
    }
  }

  // 3. Placement: cast rays against the current model.
  std::optional<Vec3> hit;
  std::optional<view::SurfaceQuery> surface;
  if (!tree.empty()) {
    surface.emplace(tree);
    const Vec3& fw = rays_.forward();
    Ray centreRay = rays_.ray(centrePx.x, centrePx.y);
    if (auto t = surface->cast(centreRay)) hit = centreRay.at(*t);
    if (!hit) {
      // No surface under the centre: the sample ray hit of median depth (a real surface
      // point, so that the part it lies on can be found), the sample rays cast together.
      std::vector<Ray> sample;
      const std::size_t stride = std::max<std::size_t>(1, px.size() / kPlacementRays);
      for (std::size_t i = 0; i < px.size(); i += stride) sample.push_back(rays_.ray(px[i].x, px[i].y));
      std::vector<std::pair<double, Vec3>> hits;
      const std::vector<view::TraceHit> found = surface->cast(sample);
      for (const view::TraceHit& h : found)
        if (h.hit) hits.push_back({blobtree::dot(h.point - rays_.eye(), fw), h.point});
      if (!hits.empty()) {
        auto mid = hits.begin() + std::ptrdiff_t(hits.size() / 2);
        std::nth_element(hits.begin(), mid, hits.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        hit = mid->second;
      }
    }
  }
  Placement place = s.place;
  if (place == Placement::Auto) place = s.action == Action::Cut ? Placement::Middle : Placement::Surface;
  if (s.depth) place = Placement::Origin;  // the explicit depth is applied below
  const bool needsPart = s.action == Action::Blend || s.action == Action::Cut || place == Placement::Middle;
  if (!hit && (needsPart || s.place == Placement::Surface))
    throw Error(std::string("this stroke must be drawn over the model (") + std::string(actionName(s.action)) +
                ", place \"" + std::string(placementName(place)) + "\"), and no part of the model lies under it");
  const NodeId part = hit && needsPart ? view::partAt(tree, *hit) : kNoNode;
  if (place == Placement::Origin) hit.reset();
  result.overSurface = hit.has_value();

  // 4. The plane: through the surface point; through the middle of the part (a cut's
  //    sweep then passes right through it); or through the world origin.
  const Vec3& fw = rays_.forward();
  Vec3 planePoint = hit.value_or(fw * s.depth.value_or(0));
  double cutLength = 0;
  if (place == Placement::Middle) {
    // Halfway between where the centre ray enters and leaves the model; when the centre
    // ray misses, the middle depth of the part's box.
    Ray r = rays_.ray(centrePx.x, centrePx.y);
    std::optional<double> tin = surface->cast(r), tout;
    if (tin) {
      const double far = *tin + 4 * blobtree::length(tree.worldBounds().hi - tree.worldBounds().lo) + 1;
      if (auto back = surface->cast(Ray{r.at(far), -r.dir})) tout = far - *back;
    }
    if (tin && tout) {
      planePoint = r.at(0.5 * (*tin + *tout));
    } else {
      Box3 b = tree.worldBounds(part);
      double dmin = INFINITY, dmax = -INFINITY;
      for (int c = 0; c < 8; ++c) {
        double d = blobtree::dot(b.corner(c) - rays_.eye(), fw);
        dmin = std::min(dmin, d), dmax = std::max(dmax, d);
      }
      planePoint = r.at(0.5 * (dmin + dmax) / blobtree::dot(r.dir, fw));
    }
  }
  // A blind cut starts where the centre ray enters the part: its plane is the surface there.
  std::optional<double> blindDepth;
  if (s.action == Action::Cut && s.cutDepth) {
    Ray r = rays_.ray(centrePx.x, centrePx.y);
    const std::optional<double> tin = surface->cast(r);
    if (!tin) throw Error("a blind cut (cut_depth) starts at the surface under the stroke's centre, and no part lies there");
    planePoint = r.at(*tin);
    blindDepth = s.cutDepth;
  }
  if (s.action == Action::Cut) {
    // A cut passes right through the part whatever plane it is drawn on.
    Box3 b = tree.worldBounds(part);
    double dp = blobtree::dot(planePoint - rays_.eye(), fw);
    for (int c = 0; c < 8; ++c)
      cutLength = std::max(cutLength, 2 * std::abs(blobtree::dot(b.corner(c) - rays_.eye(), fw) - dp));
  }
  // On a drawing board the plane is the board's: x along the view's right laid on it, and
  // its normal turned towards the viewer (the frame's third axis).
  std::optional<PlaneFrame> board;
  if (s.board) board = detail::boardFrame(*s.board, rays_);
  // A window point on the plane the curve is drawn on: the board, or the view plane through
  // planePoint.
  auto onPlane = [&](const Vec2& p) {
    if (!board) return rays_.onViewPlane(p.x, p.y, planePoint);
    auto w = hitPlane(rays_, p, *board);
    if (!w) throw Error("the stroke runs off the drawing board (behind the camera)");
    return *w;
  };
  const Vec3 centre = onPlane(centrePx);
  PlaneFrame frame{centre, board ? board->x : rays_.right(), board ? board->y : rays_.up()};
  const Action kind = s.action == Action::Blend ? s.primitive : s.action == Action::Cut ? Action::Sweep : s.action;
  if (kind == Action::Revolve) {
    // The axis: two window points (default: the vertical through the stroke's centre),
    // as a direction in the plane pointing up the screen, through the origin nearest the
    // stroke's centre.
    Vec2 a = s.axis ? s.axis->first : Vec2{centrePx.x, centrePx.y + 1};
    Vec2 b = s.axis ? s.axis->second : Vec2{centrePx.x, centrePx.y - 1};
    Vec3 wa = onPlane(a), wb = onPlane(b);
    Vec3 d = blobtree::normalize(wb - wa);
    if (blobtree::dot(d, rays_.up()) < -1e-9 ||
        (std::abs(blobtree::dot(d, rays_.up())) <= 1e-9 && blobtree::dot(d, rays_.right()) < 0))
      d = -d;
    Vec3 o = wa + d * blobtree::dot(centre - wa, d);
    frame = PlaneFrame{o, blobtree::cross(d, board ? board->normal() : -fw), d};
  }

  // 5. The curve in the plane's frame.
  blobtree::Contours curve(1);
  for (const auto& p : px) curve[0].push_back(frame.coords(onPlane(p)));
  roundCurve(curve);
  Box2 cb;
  for (const auto& p : curve[0]) cb.extend(p);
  const double side = std::max(cb.size().x, cb.size().y);

  // 6. The primitive.
  Node n = blobtree::makeNode(kind == Action::ReliefBoundary ? NodeType::Relief
                              : kind == Action::Inflate      ? NodeType::Inflation
                              : kind == Action::Sweep        ? NodeType::Sweep
                                                             : NodeType::Revolution);
  n.curve = std::move(curve);
  n.center = frame.origin;
  n.plane_x = frame.x;
  n.plane_y = frame.y;
  n.grid = options_.grid;
  n.radius = s.radius.value_or(options_.radius_fraction * side);
  n.name = s.name;
  n.color = s.color;
  if (s.width) n.width = *s.width;
  if (s.laplacian) n.laplacian = *s.laplacian;
  if (s.thickness) n.thickness = *s.thickness;
  if (kind == Action::Sweep) {
    // ShapeShop: the initial sweep length is proportional to the screen area of the curve's
    // bounding box; here its square root (a length: the geometric mean of the box's sides),
    // and for a cut, long enough to pass through the part.
    n.length = s.length.value_or(s.action == Action::Cut ? cutLength + 4 * n.radius
                                                         : std::sqrt(cb.size().x * cb.size().y));
    if (blindDepth) {
      // A blind cut runs from 2 R in front of the surface (clearing its curve around the
      // stroke) to cut_depth behind it: the sweep, centred on its plane, moves into the part.
      const double margin = 2 * n.radius;
      n.length = *blindDepth + margin;
      n.center = n.center + fw * (0.5 * (*blindDepth - margin));
    }
    n.caps = s.caps.value_or(s.action == Action::Cut ? blobtree::Caps::Sharp : blobtree::Caps::Round);
  }
  blobtree::validateNode(n);

  // 7. Join the model: inflate, sweep and revolve unite with it; blend and cut act on the
  //    part under the stroke.
  switch (s.action) {
    case Action::Blend: result.primitive = detail::joinUnder(history_, part, NodeType::Blend, std::move(n)); break;
    case Action::Cut: result.primitive = detail::joinUnder(history_, part, NodeType::Difference, std::move(n)); break;
    default:
      result.primitive = detail::joinUnder(history_, tree.empty() ? kNoNode : tree.root(), NodeType::Union, std::move(n));
      break;
  }
  // Symmetric sketching: the new primitive under a mirror node, its reflection united with it
  // (a part drawn across the plane stays as drawn where it is symmetric).
  if (s.mirror) {
    Node m = blobtree::makeNode(NodeType::Mirror);
    m.center = s.mirror->point;
    m.normal = s.mirror->normal;
    m.mirror_blend = 0;
    history_.wrap(result.primitive, std::move(m));
  }
  last_ = result.primitive;
  if (kind == Action::ReliefBoundary) relief_ = result.primitive;
  return result;
}

detail::WorldPlane Sketcher::planeOf(const Tree& tree, NodeId id, const std::string& what) const {
  // The plane where the node is now: through its own transform and its ancestors'; a twist,
  // taper or bend above it bends the plane, which a stroke cannot be laid on.
  auto plane = detail::WorldPlane::of(tree, id);
  if (!plane)
    throw Error(what + " lies under a twist, taper or bend, which bends its sketch plane; draw this stroke "
                "before the warp, or on a part without one");
  return *plane;
}

std::vector<Vec2> Sketcher::ontoPlaneOf(const Tree& tree, NodeId id, const std::vector<Vec2>& px,
                                        const std::string& what) const {
  const detail::WorldPlane plane = planeOf(tree, id, what);
  const PlaneFrame world = plane.world();
  std::vector<Vec2> out;
  for (const auto& p : px) {
    auto w = hitPlane(rays_, p, world);
    if (!w) throw Error(what + "'s plane is edge-on to this view; draw the stroke in its view");
    out.push_back(plane.coords(*w));
  }
  return out;
}

namespace {

double gap(const StrokeSample& a, const StrokeSample& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// How a piece joins a chain of samples: at the chain's back or front, reversed or not, and
// the gap there (the smallest of the four).
struct Join {
  bool atBack = true, reversed = false;
  double gap = INFINITY;
};

Join bestJoin(const std::vector<StrokeSample>& chain, const std::vector<StrokeSample>& piece) {
  Join best;
  for (const bool atBack : {true, false})
    for (const bool reversed : {false, true}) {
      const StrokeSample& end = atBack ? chain.back() : chain.front();
      // Joined at the back, the piece's first sample (its last when reversed) meets it; at the
      // front, its last (its first when reversed).
      const StrokeSample& meets = atBack != reversed ? piece.front() : piece.back();
      if (const double g = gap(end, meets); g < best.gap) best = {atBack, reversed, g};
    }
  return best;
}

}  // namespace

bool Sketcher::continuesOpenBoundary(const std::vector<StrokeSample>& samples, const blobtree::Camera& camera) const {
  View v = rays_.view();
  v.camera = camera;
  if (samples.empty() || !sameView(v)) return false;
  return bestJoin(open_->samples, samples).gap <= StrokeFilterOptions{}.close_gap_px;
}

SketchResult Sketcher::boundaryPiece(const SketchStroke& s, std::size_t index) {
  SketchResult result;
  const double tol = StrokeFilterOptions{}.close_gap_px;
  // Pieces join in window pixels: a change of view since the first one starts afresh.
  if (open_ && !sameView(rays_.view())) {
    open_.reset();
    result.note = "the view changed, so this piece starts a new boundary; ";
  }
  std::vector<StrokeSample> piece = s.points;
  if (open_) {
    const Join j = bestJoin(open_->samples, piece);
    if (j.gap > tol) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "it meets neither end of the open boundary (%.0f px away), so it starts a new one; ", j.gap);
      result.note = buf;
      open_.reset();
    } else {
      // 1. Join the piece at that end, oriented to run on from it (its meeting sample
      //    dropped: the chain's end stands for both).
      if (j.reversed) std::reverse(piece.begin(), piece.end());
      std::vector<StrokeSample>& c = open_->samples;
      if (j.atBack) {
        c.insert(c.end(), piece.begin() + 1, piece.end());
      } else {
        piece.pop_back();
        c.insert(c.begin(), piece.begin(), piece.end());
      }
      ++open_->pieces;
      // 2. Ends that meet close the boundary: made as one closed relief-boundary stroke (its
      //    samples re-timed evenly, as the pieces' clocks differ), with this piece's options.
      if (gap(c.front(), c.back()) <= tol) {
        SketchStroke closed = s;
        closed.points = std::move(c);
        for (std::size_t i = 0; i < closed.points.size(); ++i) closed.points[i].t_ms = 8.0 * double(i);
        const std::size_t pieces = open_->pieces;
        open_.reset();
        SketchResult r = run(closed, index);
        r.note = result.note + "the boundary closed from " + std::to_string(pieces) + " open strokes";
        return r;
      }
      result.note += "boundary piece " + std::to_string(open_->pieces) + ": go on from one of its ends";
      return result;
    }
  }
  open_ = OpenBoundary{std::move(piece), 1, rays_.view()};
  result.note += "boundary piece 1: draw the next from one of its ends, until they meet";
  return result;
}

SketchResult Sketcher::erase(const SketchStroke& s) {
  // The part to erase: the primitive most of the stroke's samples (16 of them) land on, as
  // the modeler's scribble picks it.
  std::vector<Vec2> px;
  for (const StrokeSample& q : s.points) px.push_back({q.x, q.y});
  const NodeId target = primitiveUnder(px, 16, [](const Node&) { return true; });
  if (target == kNoNode) throw Error("an erase stroke (a scribble) removes the part under it, and no part lies under this one");
  SketchResult r;
  r.note = std::string(blobtree::nodeTypeName(history_.tree().node(target).type)) + " #" + std::to_string(target) + " erased";
  history_.remove(target);
  return r;
}

void Sketcher::setCurrentRelief(NodeId id) {
  const Tree& tree = history_.tree();
  if (!tree.contains(id) || tree.node(id).type != NodeType::Relief)
    throw Error("node " + std::to_string(id) + " is not a relief of the model");
  relief_ = id;
}

NodeId Sketcher::primitiveUnder(const std::vector<Vec2>& px, std::size_t maxRays,
                                 const std::function<bool(const Node&)>& accept) const {
  const Tree& tree = history_.tree();
  if (tree.empty() || px.empty()) return kNoNode;
  // Up to maxRays of the stroke's samples vote for the primitive their ray meets first (of
  // those `accept` takes); the one with most votes wins.
  std::vector<Ray> rays;
  const std::size_t step = std::max<std::size_t>(1, px.size() / maxRays);
  for (std::size_t i = 0; i < px.size(); i += step) rays.push_back(rays_.ray(px[i].x, px[i].y));
  const view::SurfaceQuery surface(tree);
  const double slack = 1e-6 * (1 + blobtree::length(surface.bounds().hi - surface.bounds().lo));
  std::map<NodeId, int> votes;
  for (const view::TraceHit& h : surface.cast(rays)) {
    if (!h.hit) continue;
    const NodeId id = view::primitiveAt(tree, h.point, slack);
    if (id != kNoNode && accept(tree.node(id))) ++votes[id];
  }
  NodeId best = kNoNode;
  int most = 0;
  for (const auto& [id, n] : votes)
    if (n > most) best = id, most = n;
  return best;
}

NodeId Sketcher::reliefUnder(const std::vector<Vec2>& px) const {
  return primitiveUnder(px, kPlacementRays, [](const Node& n) { return n.type == NodeType::Relief; });
}

SketchResult Sketcher::reliefDetail(const SketchStroke& s, std::size_t index, const FilteredStroke& f) {
  const Tree& tree = history_.tree();
  // The relief under the stroke, else the current one; it becomes the current one. (A
  // refine curve is drawn from the side, where the relief is edge-on: the current one.)
  if (s.action != Action::Refine)
    if (const NodeId under = reliefUnder(windowPoints(f)); under != kNoNode) relief_ = under;
  if (relief_ == kNoNode || !tree.contains(relief_))
    throw Error("a " + std::string(actionName(s.action)) +
                " stroke details the relief it is drawn on, or the current relief, and there is none; draw a "
                "relief-boundary first or select a relief");
  const Node& rn = tree.node(relief_);
  const std::vector<Vec2> px = windowPoints(f);
  blobtree::ReliefFeature feat;
  std::string key;
  if (s.action == Action::Refine) {
    // A refine curve is drawn in a view that sees the relief's plane from the side: each
    // sample is laid on the plane through the relief's origin spanned by its normal and the
    // in-plane direction a of the view's right vector; (u, h) = (position along a, height
    // above the plane) is the boundary-height profile h(u) (RegionSketch, Liu et al., §4, Fig. 5).
    // All of it in the relief's own coordinates (it may have been moved since it was drawn).
    const detail::WorldPlane plane = planeOf(tree, relief_, "the current relief");
    const Vec3 ex = plane.local.x, ey = plane.local.y, ez = plane.local.normal();
    if (std::abs(blobtree::dot(plane.direction(rays_.forward()), ez)) > 0.85)
      throw Error("a refine curve is drawn looking along the relief's plane (from the side), and this view "
                  "looks onto it; orbit to a side view first");
    const Vec3 right = plane.direction(rays_.right());
    Vec3 a = right - ez * blobtree::dot(right, ez);
    if (blobtree::length(a) < 1e-6) throw Error("the view's right direction is normal to the relief; orbit first");
    a = blobtree::normalize(a);
    const detail::WorldPlane side{PlaneFrame{rn.center, a, ez}, plane.toWorld, plane.toLocal};
    const PlaneFrame sideWorld = side.world();
    // Keep the samples that advance along a in the stroke's main direction (a profile is a
    // function of u).
    std::vector<Vec2> prof;
    for (const auto& p : px) {
      auto w = hitPlane(rays_, p, sideWorld);
      if (!w) throw Error("the refine curve's plane is edge-on to this view");
      prof.push_back(side.coords(*w));
    }
    const double dir = prof.back().x >= prof.front().x ? 1 : -1;
    std::vector<Vec2> mono;
    for (const auto& q : prof)
      if (mono.empty() || (q.x - mono.back().x) * dir > 1e-9 * (1 + std::abs(q.x))) mono.push_back(q);
    if (mono.size() < 2) throw Error("a refine curve must run across the view (left to right or back)");
    feat.points = std::move(mono);
    feat.axis = {blobtree::dot(a, ex), blobtree::dot(a, ey)};
    // A boundary selected on this relief: the refine applies to it only.
    if (const auto sel = boundarySelection(); sel && sel->relief == relief_) feat.select = sel->curve;
    key = "refine";
  } else {
    feat.points = ontoPlaneOf(tree, relief_, px, "the current relief");
    if (s.action == Action::FeatureLine) {
      if (f.closed) feat.points.push_back(feat.points.front());
      feat.value = s.p.value_or(0.5);
      feat.width = s.gamma.value_or(0.05);
      key = "feature_lines";
    } else {
      requireClosedContour(f, index);
      if (s.action == Action::SoftBump) {
        feat.value = s.f.value_or(2.0);
        key = "soft_bumps";
      } else {
        feat.value = s.q.value_or(2.0);
        feat.width = s.band.value_or(0.04);
        key = "hard_bumps";
      }
    }
  }
  blobtree::Contours rounded{feat.points};
  roundCurve(rounded);
  feat.points = rounded[0];
  blobtree::ReliefFeatures list = std::get<blobtree::ReliefFeatures>(blobtree::getParam(rn, *blobtree::findParam(NodeType::Relief, key)));
  list.push_back(std::move(feat));
  SketchResult result;
  result.primitive = history_.setParam(relief_, key, list).id;
  result.detail = blobtree::ReliefDetailRef{relief_, key, list.size() - 1};
  return result;
}

std::optional<blobtree::Affine> localToWorld(const Tree& tree, NodeId id) { return detail::localToWorld(tree, id); }

void playStrokes(const StrokeFile& file, blobtree::Scene& scene, SketchOptions options) {
  blobtree::Tree tree = scene.tree;
  EditHistory history(tree);
  Sketcher sketcher(history, file.view, options);
  for (std::size_t i = 0; i < file.strokes.size(); ++i) sketcher.apply(file.strokes[i], i);
  if (sketcher.openBoundaryPieces() > 0)
    throw Error("the file ends with a relief boundary of " + std::to_string(sketcher.openBoundaryPieces()) +
                " open strokes whose ends never meet; draw the piece that closes it");
  scene.tree = std::move(tree);
  scene.camera = file.view.camera;
}

}  // namespace blot::sketch
