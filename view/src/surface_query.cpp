#include "blot/view/surface_query.h"

#include <algorithm>
#include <cmath>

namespace blot::view {

namespace {

// Field values at a set of points (SoA, float), on the calling thread.
struct Batch {
  std::vector<float> x, y, z, v, gx, gy, gz;
  void resize(std::size_t n) { x.resize(n), y.resize(n), z.resize(n), v.resize(n); }
  void set(std::size_t i, const Vec3& p) { x[i] = float(p.x), y[i] = float(p.y), z[i] = float(p.z); }
};

}  // namespace

std::uint64_t FieldTracer::trace(const std::vector<TraceRay>& rays, std::vector<TraceHit>& out, bool wantSurface) const {
  out.assign(rays.size(), {});
  std::uint64_t samples = 0;
  // 1. Clip to the field's box; rays that miss it are done. With a surface band, a ray
  //    marches only its band segments (where it can cross the surface) and jumps between
  //    them; one starting in a full cell is inside at once.
  std::vector<double> t(rays.size()), tend(rays.size()), tprev(rays.size());
  std::vector<std::uint32_t> active, crossed;
  std::vector<double> t0s(rays.size()), dts(rays.size());
  std::vector<std::pair<double, double>> segs;
  std::vector<std::uint32_t> seg(rays.size()), segStop(rays.size());  // current, one past the last
  // Each clipped segment is cut into kParts equal parts; part k of every ray lies in
  // region[k], the box of the points it evaluates there (segments are straight, boxes convex).
  constexpr int kParts = 16;
  Box3 region[kParts];
  for (std::size_t i = 0; i < rays.size(); ++i) {
    double t0 = rays[i].tmin, t1 = rays[i].tmax;
    if (!blobtree::clipRayToBox(rays[i].origin, rays[i].dir, bounds_, t0, t1)) continue;
    t[i] = tprev[i] = t0s[i] = t0, tend[i] = t1;
    dts[i] = (t1 - t0) / kParts;
    const Vec3 &o = rays[i].origin, &d = rays[i].dir;
    // region[k] takes the ray's points over [a, e] in part k, the part a little wider so that
    // a point on a part's end is in the regions of both parts (partOf may round either way).
    auto cover = [&](double a, double e) {
      const double slack = 1e-6 * dts[i];
      const int k0 = dts[i] > 0 ? std::clamp(int((a - t0) / dts[i]) - 1, 0, kParts - 1) : 0;
      const int k1 = dts[i] > 0 ? std::clamp(int((e - t0) / dts[i]) + 1, 0, kParts - 1) : kParts - 1;
      for (int k = k0; k <= k1; ++k) {
        const double p0 = std::max(a, t0 + k * dts[i] - slack), p1 = std::min(e, t0 + (k + 1) * dts[i] + slack);
        if (p0 <= p1) region[k].extend(o + d * p0), region[k].extend(o + d * p1);
      }
      if (dts[i] <= 0) region[kParts - 1].extend(o + d * a), region[kParts - 1].extend(o + d * e);
    };
    if (!band_) {
      cover(t0, t1);
      active.push_back(std::uint32_t(i));
      continue;
    }
    if (band_->at(o + d * t0) == SurfaceBand::Cell::Full) {
      crossed.push_back(std::uint32_t(i));
      continue;
    }
    seg[i] = std::uint32_t(segs.size());
    band_->segments(o, d, t0, t1, segs);
    segStop[i] = std::uint32_t(segs.size());
    if (seg[i] == segStop[i]) continue;  // no band cell on the way: a miss
    for (std::uint32_t q = seg[i]; q < segStop[i]; ++q) cover(segs[q].first, segs[q].second);
    t[i] = tprev[i] = segs[seg[i]].first;
    active.push_back(std::uint32_t(i));
  }
  if (active.empty() && crossed.empty()) return 0;
  // 1b. The Lipschitz bound of the field over each part's region (0: the field is 0 there,
  //     and the ray skips the part in one step).
  double L[kParts];
  for (int k = 0; k < kParts; ++k)
    L[k] = tree_.lipschitz(tree_.root(), region[k].grown(1e-9 * (1 + blobtree::length(region[k].hi - region[k].lo))), index_);
  auto partOf = [&](std::uint32_t i) {
    return dts[i] > 0 ? std::clamp(int((t[i] - t0s[i]) / dts[i]), 0, kParts - 1) : kParts - 1;
  };
  blobtree::Workspace ws;
  Batch b;
  std::vector<std::uint32_t> next;
  // 2. March all active rays together: one batched evaluation per step.
  for (int iter = 0; !active.empty() && iter < 200000; ++iter) {
    b.resize(active.size());
    for (std::size_t k = 0; k < active.size(); ++k) b.set(k, rays[active[k]].origin + rays[active[k]].dir * t[active[k]]);
    program_.evaluate({b.x.data(), b.y.data(), b.z.data(), active.size()}, {b.v.data()}, ws);
    samples += active.size();
    next.clear();
    for (std::size_t k = 0; k < active.size(); ++k) {
      const std::uint32_t i = active[k];
      const double f = b.v[k];
      if (f >= iso_) {
        crossed.push_back(i);  // the surface lies in [tprev, t]
        continue;
      }
      // At the end of a band segment (f < iso there, and the cells up to the next segment
      // are empty): on to the next one, or a miss after the last.
      const double segEnd = band_ ? segs[seg[i]].second : INFINITY;
      if (t[i] >= segEnd) {
        if (++seg[i] == segStop[i]) continue;
        tprev[i] = t[i];
        t[i] = segs[seg[i]].first;
        next.push_back(i);
        continue;
      }
      // The step may not leave the part whose bound it uses; a zero bound skips the part.
      // Steps are at least half the ray's footprint: sphere tracing approaches the surface
      // geometrically, and the last of those steps would resolve nothing the image shows.
      const int part = partOf(i);
      const double partEnd = t0s[i] + (part + 1) * dts[i];
      double step = L[part] > 0 ? (iso_ - f) / L[part] : partEnd - t[i];
      const double least = std::max(minStep_, 0.5 * (rays[i].width + rays[i].spread * t[i]));
      step = std::max(std::min(step, partEnd - t[i]), least);
      tprev[i] = t[i];
      t[i] = std::min(t[i] + step, segEnd);  // the segment's end is evaluated before leaving it
      if (t[i] <= tend[i]) next.push_back(i);
    }
    active.swap(next);
  }
  // 3. Bisect each crossing (the field is >= iso at t and < iso at tprev, or the ray started
  //    inside), all rays together.
  //    A ray with a footprint stops once its bracket is a hundredth of it.
  std::vector<double> lo(rays.size()), hi(rays.size());
  for (std::uint32_t i : crossed) lo[i] = tprev[i], hi[i] = t[i];
  std::vector<std::uint32_t> bisecting = crossed;
  for (int it = 0; it < 24 && !bisecting.empty(); ++it) {
    b.resize(bisecting.size());
    for (std::size_t k = 0; k < bisecting.size(); ++k) {
      const std::uint32_t i = bisecting[k];
      b.set(k, rays[i].origin + rays[i].dir * (0.5 * (lo[i] + hi[i])));
    }
    program_.evaluate({b.x.data(), b.y.data(), b.z.data(), bisecting.size()}, {b.v.data()}, ws);
    samples += bisecting.size();
    next.clear();
    for (std::size_t k = 0; k < bisecting.size(); ++k) {
      const std::uint32_t i = bisecting[k];
      (b.v[k] >= iso_ ? hi[i] : lo[i]) = 0.5 * (lo[i] + hi[i]);
      if (hi[i] - lo[i] >= 0.01 * (rays[i].width + rays[i].spread * hi[i])) next.push_back(i);
    }
    bisecting.swap(next);
  }
  for (std::uint32_t i : crossed) {
    out[i].hit = true;
    out[i].t = hi[i];
    out[i].point = rays[i].origin + rays[i].dir * hi[i];
  }
  // 4. Normals (the field grows inwards, so the outward normal is -grad f) and colours.
  if (wantSurface && !crossed.empty()) {
    const std::size_t n = crossed.size();
    b.resize(n);
    b.gx.resize(n), b.gy.resize(n), b.gz.resize(n);
    Box3 box;
    for (std::size_t k = 0; k < n; ++k) b.set(k, out[crossed[k]].point), box.extend(out[crossed[k]].point);
    program_.evaluate({b.x.data(), b.y.data(), b.z.data(), n}, {b.v.data(), b.gx.data(), b.gy.data(), b.gz.data()}, ws);
    std::vector<float> r(n), g(n), bl(n);
    program_.colorsInBox({b.x.data(), b.y.data(), b.z.data(), n}, r.data(), g.data(), bl.data(), box.grown(1e-6), ws);
    samples += 2 * n;
    for (std::size_t k = 0; k < n; ++k) {
      TraceHit& h = out[crossed[k]];
      Vec3 grad{b.gx[k], b.gy[k], b.gz[k]};
      double len = blobtree::length(grad);
      h.normal = len > 0 ? grad * (-1 / len) : -rays[crossed[k]].dir;
      h.color = {r[k], g[k], bl[k]};
    }
  }
  return samples;
}

SurfaceQuery::SurfaceQuery(const blobtree::Tree& tree, double iso)
    : tree_(tree), program_(blobtree::Program::compile(tree)) {
  if (tree.empty()) return;
  bounds_ = tree.worldBounds();
  if (bounds_.isEmpty()) return;
  minStep_ = 1e-5 * blobtree::length(bounds_.hi - bounds_.lo);
  tracer_.emplace(program_, tree_, bounds_, minStep_, iso);
}

std::vector<TraceHit> SurfaceQuery::cast(const std::vector<TraceRay>& rays, bool wantSurface) const {
  std::vector<TraceHit> out(rays.size());
  if (tracer_) tracer_->trace(rays, out, wantSurface);
  return out;
}

std::vector<TraceHit> SurfaceQuery::cast(const std::vector<Ray>& rays, bool wantSurface) const {
  std::vector<TraceRay> tr(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) tr[i] = {rays[i].origin, rays[i].dir, 0, INFINITY};
  return cast(tr, wantSurface);
}

std::optional<double> SurfaceQuery::cast(const Ray& ray) const {
  const std::vector<TraceHit> h = cast(std::vector<Ray>{ray});
  if (!h[0].hit) return std::nullopt;
  return h[0].t;
}

NodeId primitiveAt(const blobtree::Tree& t, const Vec3& p, double slack, NodeId within) {
  if (t.empty()) return blobtree::kNoNode;
  NodeId best = blobtree::kNoNode;
  double bestValue = 0;
  for (NodeId id : t.subtree(within == blobtree::kNoNode ? t.root() : within)) {
    if (!blobtree::isPrimitive(t.node(id).type) || !t.worldBounds(id).grown(slack).contains(p)) continue;
    // The path from the root to the primitive, each operator keeping only the child on it.
    blobtree::Tree path;
    NodeId child = id;
    path.put(t.node(id));
    for (NodeId a = t.parentOf(id); a != blobtree::kNoNode; child = a, a = t.parentOf(a)) {
      blobtree::Node n = t.node(a);
      n.children = {child};
      path.put(n);
    }
    path.setRoot(child);
    path.relink();
    const double v = blobtree::Program::compile(path).value(p);
    if (v > bestValue) bestValue = v, best = id;
  }
  return best;
}

NodeId partAt(const blobtree::Tree& tree, const Vec3& p) {
  if (tree.empty()) return blobtree::kNoNode;
  const blobtree::Node& root = tree.node(tree.root());
  if (root.type != blobtree::NodeType::Union || root.transform) return tree.root();
  // The root's child on the path from the root to the primitive.
  NodeId n = primitiveAt(tree, p);
  if (n == blobtree::kNoNode) return root.children.front();
  while (tree.parentOf(n) != tree.root()) n = tree.parentOf(n);
  return n;
}

}  // namespace blot::view
