#include "blot/sketch/strokes3d.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "blot/blobtree/json.h"
#include "blot/blobtree/json_reader.h"
#include "blot/sketch/patch_fit.h"
#include "join_under.h"

namespace blot::sketch {

using blobtree::Box2;
using blobtree::Box3;
using blobtree::Node;
using blobtree::NodeId;
using blobtree::NodeType;
using blobtree::Vec2;
using blobtree::Vec3;
using json::Type;
using json::Value;

// ---- the file ------------------------------------------------------------------------------

Strokes3DFile parseStrokes3D(std::string_view text, const std::string& file) {
  const Value doc = json::parse(text, file);
  const json::Reader r(file);
  r.expectType(doc, Type::Object, "a 3D stroke file");
  const Value& format = r.require(doc, "format", "the 3D stroke file");
  if (r.str(format, "format") != "blot-strokes3d") r.fail(format, "format must be \"blot-strokes3d\"");
  r.onlyKeys(doc, {"format", "version", "radius", "buffer", "strokes"}, "the 3D stroke file");
  const Value& version = r.require(doc, "version", "the 3D stroke file");
  if (r.number(version, "version") != 1) r.fail(version, "version must be 1");
  Strokes3DFile f;
  auto positive = [&](const Value& v, const std::string& what, double hi) {
    const double x = r.number(v, what);
    if (!(x > 0 && x <= hi)) r.fail(v, what + " must be in (0, " + json::formatNumber(hi) + "]");
    return x;
  };
  if (const Value* v = doc.find("radius")) f.radius = positive(*v, "radius", 1e6);
  if (const Value* v = doc.find("buffer")) f.buffer = positive(*v, "buffer", 1e6);
  const Value& strokes = r.require(doc, "strokes", "the 3D stroke file");
  r.expectType(strokes, Type::Array, "strokes");
  if (strokes.array.empty()) r.fail(strokes, "the 3D stroke file has no strokes (\"strokes\" is empty)");
  if (strokes.array.size() > kMaxStrokes3D)
    r.fail(strokes, "at most " + std::to_string(kMaxStrokes3D) + " strokes (" + std::to_string(strokes.array.size()) + ")");
  for (std::size_t i = 0; i < strokes.array.size(); ++i) {
    const Value& s = strokes.array[i];
    const std::string what = "strokes[" + std::to_string(i) + "]";
    r.expectType(s, Type::Object, what);
    r.onlyKeys(s, {"points", "radius", "color", "name"}, what);
    Stroke3D st;
    const Value& pts = r.require(s, "points", what);
    r.expectType(pts, Type::Array, what + ".points");
    if (pts.array.size() < 2) r.fail(pts, what + ".points needs at least 2 points");
    if (pts.array.size() > kMaxStrokePoints3D)
      r.fail(pts, what + ".points: at most " + std::to_string(kMaxStrokePoints3D) + " points");
    for (std::size_t k = 0; k < pts.array.size(); ++k) {
      const Vec3 p = r.vec3(pts.array[k], what + ".points[" + std::to_string(k) + "]");
      for (int c = 0; c < 3; ++c)
        if (!(std::abs(p[c]) <= 1e6)) r.fail(pts.array[k], what + ".points[" + std::to_string(k) + "] must be within 1e6");
      st.points.push_back(p);
    }
    if (const Value* v = s.find("radius")) st.radius = positive(*v, what + ".radius", 1e6);
    if (const Value* v = s.find("color")) {
      const Vec3 c = r.vec3(*v, what + ".color");
      for (int k = 0; k < 3; ++k)
        if (!(c[k] >= 0 && c[k] <= 1)) r.fail(*v, what + ".color components must be in [0, 1]");
      st.color = c;
    }
    if (const Value* v = s.find("name")) st.name = r.str(*v, what + ".name");
    f.strokes.push_back(std::move(st));
  }
  return f;
}

Strokes3DFile loadStrokes3D(const std::string& path) {
  return parseStrokes3D(blobtree::readTextFile(path, blobtree::kMaxSceneBytes), path);
}

std::string writeStrokes3D(const Strokes3DFile& f) {
  Value doc = Value::makeObject();
  doc.set("format", Value::makeString("blot-strokes3d"));
  doc.set("version", Value::makeNumber(1));
  doc.set("radius", Value::makeNumber(f.radius));
  if (f.buffer > 0) doc.set("buffer", Value::makeNumber(f.buffer));
  auto vec = [](const Vec3& v) {
    Value a = Value::makeArray();
    for (int i = 0; i < 3; ++i) a.push(Value::makeNumber(v[i]));
    return a;
  };
  Value strokes = Value::makeArray();
  for (const Stroke3D& s : f.strokes) {
    Value o = Value::makeObject();
    Value pts = Value::makeArray();
    for (const Vec3& p : s.points) pts.push(vec(p));
    o.set("points", std::move(pts));
    if (s.radius > 0) o.set("radius", Value::makeNumber(s.radius));
    if (s.color) o.set("color", vec(*s.color));
    if (!s.name.empty()) o.set("name", Value::makeString(s.name));
    strokes.push(std::move(o));
  }
  doc.set("strokes", std::move(strokes));
  return json::write(doc);
}

// ---- resampling ----------------------------------------------------------------------------

std::vector<Vec3> resample3D(const std::vector<Vec3>& points, double spacing) {
  std::vector<Vec3> p;
  for (const Vec3& q : points)
    if (p.empty() || blobtree::length(q - p.back()) > 1e-12) p.push_back(q);
  if (p.size() < 2 || !(spacing > 0)) return p;
  std::vector<double> arc(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) arc[i] = arc[i - 1] + blobtree::length(p[i] - p[i - 1]);
  const double L = arc.back();
  // Even steps along the length: n segments of at most `spacing`.
  const std::size_t n = std::max<std::size_t>(1, std::size_t(std::ceil(L / spacing)));
  std::vector<Vec3> out;
  out.reserve(n + 1);
  std::size_t seg = 0;
  for (std::size_t k = 0; k <= n; ++k) {
    const double s = L * double(k) / double(n);
    while (seg + 2 < p.size() && arc[seg + 1] < s) ++seg;
    const double len = arc[seg + 1] - arc[seg];
    const double t = len > 0 ? std::clamp((s - arc[seg]) / len, 0.0, 1.0) : 0.0;
    out.push_back(p[seg] + (p[seg + 1] - p[seg]) * t);
  }
  return out;
}

// ---- grouping ------------------------------------------------------------------------------

StrokeGrouper::StrokeGrouper(const blobtree::Tree& base, GroupingOptions options) : options_(options) {
  if (!(options_.minVotes > 0 && options_.minVotes <= 1)) throw Error("minVotes must be in (0, 1]");
  tree_ = base;
  // The root: a union whose children are the groups, each a blend (existing children that are
  // not blends are wrapped in one so strokes can join them).
  std::vector<NodeId> existing;
  if (!tree_.empty()) {
    const Node& r = tree_.node(tree_.root());
    if (r.type == NodeType::Union && !r.transform && !r.color) {
      root_ = r.id;
      existing = r.children;
    } else {
      existing = {r.id};
    }
  }
  if (root_ == blobtree::kNoNode) {
    Node u = blobtree::makeNode(NodeType::Union);
    u.id = tree_.allocateId();
    u.name = "3D strokes";
    u.children = existing;
    tree_.put(u);
    tree_.setRoot(u.id);
    root_ = u.id;
  }
  std::vector<NodeId>& children = tree_.mutableNode(root_).children;
  for (NodeId& c : children) {
    if (tree_.node(c).type != NodeType::Blend) {
      Node b = blobtree::makeNode(NodeType::Blend);
      b.id = tree_.allocateId();
      b.name = "group " + std::to_string(groups_.size() + 1);
      b.children = {c};
      tree_.put(b);
      c = b.id;
    }
    groups_.emplace_back().blend = c;
  }
  tree_.relink();
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    pending_.push_back({tree_.worldBounds(groups_[g].blend), g});
    // A group holding a patch that kept its strokes (and is not moved) is fitted again, with
    // them, when strokes join it.
    StrokeGroup& grp = groups_[g];
    const Node& blend = tree_.node(grp.blend);
    if (blend.transform || tree_.node(root_).transform) continue;
    for (NodeId c : blend.children) {
      const Node& n = tree_.node(c);
      if (n.type != NodeType::Patch || n.transform || n.strokes.size() < 2) continue;
      grp.patch = c, grp.strokes = n.strokes, grp.radius = 0.5 * n.thickness;
      break;
    }
  }
}

StrokeGrouper::Cell StrokeGrouper::cellOf(const Vec3& p) const {
  return {std::int64_t(std::floor(p.x / cell_)), std::int64_t(std::floor(p.y / cell_)),
          std::int64_t(std::floor(p.z / cell_))};
}

void StrokeGrouper::registerBounds(std::size_t group, const Box3& box) {
  if (box.isEmpty()) return;
  const Cell lo = cellOf(box.lo), hi = cellOf(box.hi);
  // Guard against huge boxes (a base scene far larger than the strokes): at most ~1M cells.
  const double cells = double(hi[0] - lo[0] + 1) * double(hi[1] - lo[1] + 1) * double(hi[2] - lo[2] + 1);
  if (cells > 1e6) return;
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        std::vector<std::size_t>& v = grid_[{x, y, z}];
        if (std::find(v.begin(), v.end(), group) == v.end()) v.push_back(group);
      }
}

void StrokeGrouper::unregister(std::size_t group) {
  for (auto it = grid_.begin(); it != grid_.end();) {
    std::vector<std::size_t>& v = it->second;
    v.erase(std::remove(v.begin(), v.end(), group), v.end());
    it = v.empty() ? grid_.erase(it) : std::next(it);
  }
}

bool StrokeGrouper::refit(std::size_t g, double buffer, const std::optional<Vec3>& color) {
  StrokeGroup& grp = groups_[g];
  // The shell is as thick as the tubes, with their falloff; the trim region reaches the
  // buffer beyond the strokes, and the domain leaves room for the shell to close inside it.
  const double thickness = 2 * grp.radius, R = grp.radius / blobtree::kernelIsoRadius(blobtree::Kernel::Wyvill);
  std::string why;
  const std::optional<PatchFit> fit = fitPatch(grp.strokes, shellFitOptions(thickness, R, buffer), &why);
  if (!fit) {
    grp.tubesBecause = why;
    return false;
  }
  Node patch = patchNode(*fit, thickness, R);
  patch.id = grp.patch != blobtree::kNoNode ? grp.patch : tree_.allocateId();
  patch.name = "patch " + std::to_string(g + 1);
  patch.color = grp.patch != blobtree::kNoNode ? tree_.node(grp.patch).color : color;
  tree_.put(patch);
  // The patch takes the tubes' place in the group's blend.
  std::vector<NodeId>& kids = tree_.mutableNode(grp.blend).children;
  for (NodeId t : grp.tubes) {
    kids.erase(std::remove(kids.begin(), kids.end(), t), kids.end());
    tree_.erase(t);
  }
  if (std::find(kids.begin(), kids.end(), patch.id) == kids.end()) kids.push_back(patch.id);
  grp.tubes.clear();
  grp.patch = patch.id;
  grp.fitError = fit->maxError;
  grp.tubesBecause.clear();
  tree_.relink();
  // Votes now go to the surface grown by the buffer: boxes round samples of the trimmed
  // surface, a cell apart.
  unregister(g);
  Box2 tb;
  for (const Vec2& q : fit->trim) tb.extend(q);
  const double step = 0.5 * cell_;
  const std::vector<std::vector<Vec2>> trim{fit->trim};
  std::vector<Vec3> samples;
  for (double v = tb.lo.y; v <= tb.hi.y + step; v += step)
    for (double u = tb.lo.x; u <= tb.hi.x + step; u += step) {
      if (blobtree::contourSignedDistance(trim, {u, v}) > step) continue;
      const Vec3 p = fit->surface.point({u, v});
      samples.push_back(p);
      registerBounds(g, Box3::of(p, p).grown(0.5 * thickness + buffer + step));
    }
  blendOverlapping(g, samples);
  return true;
}

void StrokeGrouper::blendOverlapping(std::size_t g, const std::vector<Vec3>& samples) {
  for (std::size_t h = 0; h < groups_.size(); ++h) {
    if (h == g || groups_[h].patch == blobtree::kNoNode || !tree_.contains(groups_[h].patch)) continue;
    if (detail::pointsInReach(tree_.node(groups_[h].patch), samples) == 0) continue;
    // The two group blends under one blend of the root union: a new one, or the one that
    // already holds either (the two merged when both have one).
    const NodeId a = groups_[g].blend, b = groups_[h].blend;
    const NodeId pa = tree_.parentOf(a), pb = tree_.parentOf(b);
    if (pa == pb && pa != root_) continue;  // already blended together
    auto detach = [&](NodeId parent, NodeId child) {
      std::vector<NodeId>& kids = tree_.mutableNode(parent).children;
      kids.erase(std::remove(kids.begin(), kids.end(), child), kids.end());
    };
    if (pa == root_ && pb == root_) {
      Node joint = blobtree::makeNode(NodeType::Blend);
      joint.id = tree_.allocateId();
      joint.name = "blended patches";
      joint.children = {b, a};
      std::vector<NodeId>& kids = tree_.mutableNode(root_).children;
      *std::find(kids.begin(), kids.end(), b) = joint.id;
      detach(root_, a);
      tree_.put(joint);
    } else if (pa == root_) {
      detach(root_, a);
      tree_.mutableNode(pb).children.push_back(a);
    } else if (pb == root_) {
      detach(root_, b);
      tree_.mutableNode(pa).children.push_back(b);
    } else {
      // Both already blended with others: pb's groups join pa's.
      for (NodeId c : tree_.node(pb).children) tree_.mutableNode(pa).children.push_back(c);
      detach(root_, pb);
      tree_.erase(pb);
    }
    tree_.relink();
  }
}

std::size_t StrokeGrouper::add(const Stroke3D& stroke, double defaultRadius, double bufferIn) {
  const double r = stroke.radius > 0 ? stroke.radius : defaultRadius;
  if (!(r > 0 && r <= 1e6)) throw Error("a 3D stroke needs a radius in (0, 1e6]");
  const double buffer = bufferIn > 0 ? bufferIn : 2 * r;
  // 1. The tube's centre line: evenly resampled, half a radius apart (at most 2000 points).
  double length = 0;
  for (std::size_t i = 1; i < stroke.points.size(); ++i) length += blobtree::length(stroke.points[i] - stroke.points[i - 1]);
  if (!(length > 1e-9 * std::max(1.0, r))) throw Error("a 3D stroke needs at least 2 distinct points");
  const std::vector<Vec3> line = resample3D(stroke.points, std::max(0.5 * r, length / 2000));
  // 2. The grid exists from the first stroke on: cells of the buffer's size.
  if (cell_ == 0) {
    cell_ = buffer;
    for (const auto& [box, g] : pending_) registerBounds(g, box.grown(buffer));
    pending_.clear();
  }
  // 3. Votes: each sample votes for every group whose (grown) node bounds cover its cell.
  std::vector<std::size_t> votes(groups_.size(), 0);
  for (const Vec3& p : line) {
    auto it = grid_.find(cellOf(p));
    if (it == grid_.end()) continue;
    for (std::size_t g : it->second) ++votes[g];
  }
  std::size_t best = groups_.size();
  for (std::size_t g = 0; g < votes.size(); ++g)
    if (votes[g] > 0 && (best == groups_.size() || votes[g] > votes[best])) best = g;
  const bool join = best < groups_.size() && double(votes[best]) >= options_.minVotes * double(line.size());
  // 4. The tube: a polyline primitive whose surface is at radius r.
  Node tube = blobtree::makeNode(NodeType::Polyline);
  tube.id = tree_.allocateId();
  tube.points = line;
  tube.radius = r / blobtree::kernelIsoRadius(blobtree::Kernel::Wyvill);
  tube.name = stroke.name.empty() ? "stroke " + std::to_string(tube.id) : stroke.name;
  tube.color = stroke.color;
  tree_.put(tube);
  std::size_t group = best;
  if (join) {
    tree_.mutableNode(groups_[best].blend).children.push_back(tube.id);
  } else {
    Node b = blobtree::makeNode(NodeType::Blend);
    b.id = tree_.allocateId();
    b.name = "group " + std::to_string(groups_.size() + 1);
    b.children = {tube.id};
    tree_.put(b);
    tree_.mutableNode(root_).children.push_back(b.id);
    groups_.emplace_back().blend = b.id;
    group = groups_.size() - 1;
  }
  tree_.relink();
  // 5. With patches, a group of two strokes or more is fitted again (the tube just made
  //    gives way to the patch), unless its strokes have no surface.
  StrokeGroup& grp = groups_[group];
  grp.tubes.push_back(tube.id);
  if (options_.fit == StrokeFit::Patches) {
    grp.strokes.push_back(line);
    if (grp.radius == 0) grp.radius = r;
    if (grp.strokes.size() == 1) grp.tubesBecause = "a single stroke stays a tube";
    if (grp.strokes.size() >= 2 && refit(group, buffer, stroke.color)) return group;
  }
  // 6. The group's bounds grow by this stroke's segments, each with the buffer zone.
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    Box3 b;
    b.extend(line[i]);
    b.extend(line[i + 1]);
    registerBounds(group, b.grown(r + buffer));
  }
  return group;
}

StrokesScene strokesScene(const Strokes3DFile& f, const blobtree::Scene* base, GroupingOptions options) {
  StrokesScene out;
  if (base) out.scene = *base;
  StrokeGrouper grouper(out.scene.tree, options);
  for (std::size_t i = 0; i < f.strokes.size(); ++i) {
    try {
      grouper.add(f.strokes[i], f.radius, f.buffer);
    } catch (const Error& e) {
      throw Error("stroke " + std::to_string(i) + ": " + e.message());
    }
  }
  out.scene.tree = grouper.tree();
  out.scene.tree.checkInvariants();
  for (std::size_t g = 0; g < grouper.groupCount(); ++g) out.groups.push_back(grouper.group(g));
  if (!base && !out.scene.tree.empty()) {
    // Frame the strokes: look at their bounds' centre from the front, a little above and to
    // the right, far enough for the bounding sphere to fit the field of view.
    blobtree::Camera& cam = out.scene.camera;
    const Box3 b = out.scene.tree.worldBounds();
    const Vec3 c = (b.lo + b.hi) * 0.5;
    const double r = 0.5 * blobtree::length(b.hi - b.lo);
    const double d = 1.05 * r / std::sin(0.5 * cam.fov * std::numbers::pi / 180);
    cam.target = c;
    cam.eye = c + blobtree::normalize(Vec3{0.35, 0.3, 1}) * d;
    cam = blobtree::clampCamera(cam);
  }
  return out;
}

}  // namespace blot::sketch
