#include "blot/blobtree/eval_reference.h"

#include <numbers>

#include "field_math.h"
#include "sketch_primitive.h"

namespace blot::blobtree {

// Per-node data derived once from the tree: inverse transform, local box, warp frame.
struct ReferenceEvaluator::Record {
  const Node* node = nullptr;
  bool hasTransform = false;
  Affine inverse;     // parent -> local
  Mat3 gradMap;       // (T^-1 linear)^T: local gradient -> parent gradient
  Box3 localBox;      // support of the raw field, in local space
  detail::WarpSetup warp;
  Affine mirror;        // mirror: the reflection in its plane
  double tanAngle = 0;  // bounded blend
  std::shared_ptr<const detail::PlanarField> sketch;  // inflation, sweep, revolution, relief
};

ReferenceEvaluator::ReferenceEvaluator(const Tree& tree) : tree_(tree) {
  if (tree.empty()) return;
  for (NodeId id : tree.subtree(tree.root())) {
    auto r = std::make_unique<Record>();
    const Node& n = tree.node(id);
    r->node = &n;
    if (n.transform) {
      r->hasTransform = true;
      r->inverse = n.transform->matrix().inverse();
      r->gradMap = r->inverse.linear.transposed();
    }
    r->localBox = tree.localBounds(id);
    r->warp = detail::warpSetup(n);
    if (n.type == NodeType::Mirror) r->mirror = detail::mirrorMap(n);
    r->tanAngle = std::tan(n.angle * std::numbers::pi / 180.0);
    if (hasBuiltField(n.type)) r->sketch = detail::planarField(n);
    records_[id] = std::move(r);
  }
}

ReferenceEvaluator::~ReferenceEvaluator() = default;

FieldSample ReferenceEvaluator::sample(const Vec3& p, bool grad) const {
  if (tree_.empty()) return {};
  return eval(tree_.root(), p, grad);
}

FieldSample ReferenceEvaluator::eval(NodeId id, const Vec3& p, bool grad) const {
  const Record& r = *records_.at(id);
  Vec3 q = r.hasTransform ? r.inverse.apply(p) : p;
  // Compact support: nothing outside the node's box (the main traversal speed-up).
  if (!r.localBox.contains(q)) return {};
  FieldSample s = evalRaw(r, q, grad);
  if (r.hasTransform && grad) s.gradient = r.gradMap * s.gradient;
  return s;
}

namespace {

// Kernel of a squared distance d2 with d = p - (closest skeleton point), grad d2 = 2d.
FieldSample primitiveSample(const Node& n, double d2, const Vec3& d) {
  double invR2 = 1.0 / (n.radius * n.radius);
  double dg;
  FieldSample s;
  s.value = detail::kernel(n.kernel, d2 * invR2, dg);
  s.gradient = d * (2 * dg * invR2);
  return s;
}

Vec3 segmentOffset(const Vec3& p, const Vec3& a, const Vec3& b) {
  Vec3 ab = b - a;
  double l2 = dot(ab, ab);
  double s = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return p - (a + ab * s);
}

}  // namespace

FieldSample ReferenceEvaluator::evalRaw(const Record& r, const Vec3& q, bool grad) const {
  const Node& n = *r.node;
  switch (n.type) {
    case NodeType::Point: {
      Vec3 d = q - n.center;
      return primitiveSample(n, dot(d, d), d);
    }
    case NodeType::Segment: {
      Vec3 d = segmentOffset(q, n.a, n.b);
      return primitiveSample(n, dot(d, d), d);
    }
    case NodeType::Disc:
    case NodeType::Ring: {
      // Split q - c into the height h along the normal and the radial part of length r.
      Vec3 m = normalize(n.normal);
      Vec3 w = q - n.center;
      double h = dot(m, w);
      Vec3 radial = w - m * h;
      double rl = length(radial);
      double rho = n.type == NodeType::Disc ? n.disc_radius : n.ring_radius;
      if (n.type == NodeType::Disc && rl <= rho) return primitiveSample(n, h * h, m * h);
      if (rl < 1e-12) return primitiveSample(n, rho * rho + h * h, m * h);  // ring axis
      Vec3 d = m * h + radial * (1 - rho / rl);
      return primitiveSample(n, dot(d, d), d);
    }
    case NodeType::Polyline: {
      if (!n.radii.empty()) {
        // A tapered tube: each segment's field g(d^2 / R(s)^2) with the support radius R
        // interpolated at the nearest point's parameter s; their union (the largest).
        FieldSample best;
        for (std::size_t i = 0; i + 1 < n.points.size(); ++i) {
          const Vec3 a = n.points[i], ab = n.points[i + 1] - a;
          const double l2 = dot(ab, ab);
          const double s = l2 > 0 ? std::clamp(dot(q - a, ab) / l2, 0.0, 1.0) : 0.0;
          const Vec3 d = q - (a + ab * s);
          const double r0 = n.radii[i], dr = n.radii[i + 1] - r0, R = r0 + dr * s;
          const double invR2 = 1 / (R * R), d2 = dot(d, d);
          double dg;
          const double v = detail::kernel(n.kernel, d2 * invR2, dg);
          if (v <= best.value) continue;
          // grad(d^2 / R^2) = 2 d / R^2 - 2 d^2 / R^3 grad R, grad R = dr ab / l2 inside the segment.
          Vec3 g = d * (2 * dg * invR2);
          if (s > 0 && s < 1) g += ab * (-2 * dg * invR2 * d2 / R * dr / l2);
          best = {v, g};
        }
        return best;
      }
      // Distance to the polyline: the nearest of its segments (a union, so joints don't bulge).
      double best = std::numeric_limits<double>::infinity();
      Vec3 bestD;
      for (std::size_t i = 0; i + 1 < n.points.size(); ++i) {
        Vec3 d = segmentOffset(q, n.points[i], n.points[i + 1]);
        double d2 = dot(d, d);
        if (d2 < best) best = d2, bestD = d;
      }
      return primitiveSample(n, best, bestD);
    }
    case NodeType::Inflation:
    case NodeType::Sweep:
    case NodeType::Revolution:
    case NodeType::Relief:
    case NodeType::Patch: {
      FieldSample s;
      s.value = r.sketch->value(q, grad ? &s.gradient : nullptr);
      return s;
    }
    case NodeType::Blend: {
      FieldSample s;
      for (NodeId c : n.children) {
        FieldSample cs = eval(c, q, grad);
        s.value += cs.value;
        s.gradient += cs.gradient;
      }
      if (s.value >= 1) s = {1.0, {}};  // clamp the sum before anyone uses 1 - f
      return s;
    }
    case NodeType::Union:
    case NodeType::Intersection: {
      bool isUnion = n.type == NodeType::Union;
      FieldSample s;
      for (std::size_t i = 0; i < n.children.size(); ++i) {
        FieldSample cs = eval(n.children[i], q, grad);
        if (i == 0 || (isUnion ? cs.value > s.value : cs.value < s.value)) s = cs;
      }
      return s;
    }
    case NodeType::Difference: {
      // A - B1 - B2 ... = min(fA, 1 - fB1, 1 - fB2, ...).
      FieldSample s = eval(n.children[0], q, grad);
      for (std::size_t i = 1; i < n.children.size(); ++i) {
        FieldSample cs = eval(n.children[i], q, grad);
        if (1 - cs.value < s.value) s = {1 - cs.value, -cs.gradient};
      }
      return s;
    }
    case NodeType::Ricci: {
      // (sum f_i^n)^(1/n); gradient (sum f^n)^(1/n - 1) sum f_i^(n-1) grad f_i.
      double sum = 0;
      Vec3 g;
      for (NodeId c : n.children) {
        FieldSample cs = eval(c, q, grad);
        if (cs.value <= 0) continue;
        sum += std::pow(cs.value, n.n);
        g += cs.gradient * std::pow(cs.value, n.n - 1);
      }
      if (sum <= 0) return {};
      FieldSample s{std::pow(sum, 1 / n.n), g * std::pow(sum, 1 / n.n - 1)};
      if (s.value >= 1) s = {1.0, {}};
      return s;
    }
    case NodeType::BoundedBlend: {
      // Folded left over the children: ((c0 # c1) # c2) ...
      FieldSample s = eval(n.children[0], q, grad);
      for (std::size_t i = 1; i < n.children.size(); ++i) {
        FieldSample cs = eval(n.children[i], q, grad);
        double d1, d2;
        double v = detail::boundedBlend(r.tanAngle, s.value, cs.value, d1, d2);
        s = {v, s.gradient * d1 + cs.gradient * d2};
      }
      return s;
    }
    case NodeType::Transform: return eval(n.children[0], q, grad);
    case NodeType::Mirror: {
      // f(q) and f(R q); R is symmetric, so the image's gradient is R grad f(R q).
      FieldSample a = eval(n.children[0], q, grad), b = eval(n.children[0], r.mirror.apply(q), grad);
      b.gradient = r.mirror.linear * b.gradient;
      if (n.mirror_blend == 0) return a.value >= b.value ? a : b;
      const FieldSample sum{a.value + b.value, a.gradient + b.gradient};
      return sum.value >= 1 ? FieldSample{1.0, {}} : sum;  // clamped as a blend's sum
    }
    case NodeType::Twist:
    case NodeType::Taper:
    case NodeType::Bend: {
      const detail::WarpSetup& w = r.warp;
      if (w.identity) return eval(n.children[0], q, grad);
      const detail::WarpFrame& f = w.frame;
      double p0 = dot(f.e0, q), p1 = dot(f.e1, q), p2 = dot(f.e2, q), q0, q1, q2, J[9];
      if (n.type == NodeType::Twist) detail::twistInverse(w.k, p0, p1, p2, q0, q1, q2, J);
      else if (n.type == NodeType::Taper) detail::taperInverse(w.k, p0, p1, p2, q0, q1, q2, J);
      else detail::bendInverse(w.k, w.lo, w.hi, p0, p1, p2, q0, q1, q2, J);
      FieldSample cs = eval(n.children[0], f.e0 * q0 + f.e1 * q1 + f.e2 * q2, grad);
      if (grad) {
        // grad f = J^T grad f_child, with both in frame coordinates.
        double g0 = dot(f.e0, cs.gradient), g1 = dot(f.e1, cs.gradient), g2 = dot(f.e2, cs.gradient);
        double h0 = J[0] * g0 + J[3] * g1 + J[6] * g2;
        double h1 = J[1] * g0 + J[4] * g1 + J[7] * g2;
        double h2 = J[2] * g0 + J[5] * g1 + J[8] * g2;
        cs.gradient = f.e0 * h0 + f.e1 * h1 + f.e2 * h2;
      }
      return cs;
    }
  }
  return {};
}

Color ReferenceEvaluator::color(const Vec3& p) const {
  Color c = kDefaultColor;
  if (!tree_.empty()) colorEval(tree_.root(), p, c);
  return c;
}

// Returns the node's field value at p (parent space) and writes its colour there.
double ReferenceEvaluator::colorEval(NodeId id, const Vec3& p, Color& c) const {
  const Record& r = *records_.at(id);
  const Node& n = *r.node;
  Vec3 q = r.hasTransform ? r.inverse.apply(p) : p;
  double v = eval(id, p, false).value;
  if (isPrimitive(n.type)) {
    c = n.color.value_or(kDefaultColor);
    return v;
  }
  if (n.color) {
    c = *n.color;
    return v;
  }
  if (!r.localBox.contains(q)) {
    // No field here: report the first child's colour so the answer is still defined.
    return colorEval(n.children[0], q, c), 0.0;
  }
  Vec3 cq = q;
  if (n.type == NodeType::Mirror) {
    // The colour of the copy whose field is larger there.
    const Vec3 rq = r.mirror.apply(q);
    return colorEval(n.children[0], eval(n.children[0], q, false).value >= eval(n.children[0], rq, false).value ? q : rq, c), v;
  }
  if (nodeClass(n.type) == NodeClass::Warp && !r.warp.identity) {
    const detail::WarpFrame& f = r.warp.frame;
    double p0 = dot(f.e0, q), p1 = dot(f.e1, q), p2 = dot(f.e2, q), q0, q1, q2;
    if (n.type == NodeType::Twist) detail::twistInverse(r.warp.k, p0, p1, p2, q0, q1, q2, (double*)nullptr);
    else if (n.type == NodeType::Taper) detail::taperInverse(r.warp.k, p0, p1, p2, q0, q1, q2, (double*)nullptr);
    else detail::bendInverse(r.warp.k, r.warp.lo, r.warp.hi, p0, p1, p2, q0, q1, q2, (double*)nullptr);
    cq = f.e0 * q0 + f.e1 * q1 + f.e2 * q2;
  }
  switch (n.type) {
    case NodeType::Blend:
    case NodeType::Ricci:
    case NodeType::BoundedBlend: {
      // Blend colours by each child's field contribution.
      Color sum{0, 0, 0}, first;
      double wsum = 0;
      for (std::size_t i = 0; i < n.children.size(); ++i) {
        Color cc;
        double w = colorEval(n.children[i], cq, cc);
        if (i == 0) first = cc;
        sum += cc * w;
        wsum += w;
      }
      c = wsum > 0 ? sum / wsum : first;
      return v;
    }
    case NodeType::Union:
    case NodeType::Intersection:
    case NodeType::Difference: {
      // The child that decides the value decides the colour.
      double best = 0;
      for (std::size_t i = 0; i < n.children.size(); ++i) {
        Color cc;
        double w = colorEval(n.children[i], cq, cc);
        double key = (n.type == NodeType::Difference && i > 0) ? 1 - w : w;
        bool take = i == 0 || (n.type == NodeType::Union ? key > best : key < best);
        if (take) best = key, c = cc;
      }
      return v;
    }
    default: colorEval(n.children[0], cq, c); return v;
  }
}

}  // namespace blot::blobtree
