// Random BlobTrees for property tests: every node type, random parameters and transforms,
// deterministic for a seed. Header-only test helper.
#pragma once

#include <random>

#include "blot/blobtree/node.h"
#include "blot/blobtree/program.h"

namespace blot::test {

using namespace blot::blobtree;

// Points as float structure-of-arrays relative to an origin, for the compiled program.
struct Points {
  std::vector<float> x, y, z;
  Vec3 origin{};
  std::size_t size() const { return x.size(); }
  void add(const Vec3& p) {
    x.push_back(float(p.x - origin.x)), y.push_back(float(p.y - origin.y)), z.push_back(float(p.z - origin.z));
  }
  // The world point that the program sees (the float offset from the origin, in double).
  Vec3 at(std::size_t i) const { return origin + Vec3{x[i], y[i], z[i]}; }
  PointsSoA soa() const { return {x.data(), y.data(), z.data(), x.size(), origin}; }
};

// The tree with its root under `parent` (a warp or transform node; its id and children are
// set here).
inline Tree under(const Tree& t, Node parent) {
  Tree out = t;
  out.reserveId(t.nextId());
  parent.id = out.allocateId();
  parent.children = {t.root()};
  out.put(parent);
  out.setRoot(parent.id);
  out.relink();
  out.checkInvariants();
  return out;
}

// The tree moved by `offset`: its root under a translation.
inline Tree translated(const Tree& t, const Vec3& offset) {
  Node move = makeNode(NodeType::Transform);
  move.transform = Transform{};
  move.transform->translate = offset;
  return under(t, move);
}

// A tree op(kids...) with fresh ids (a lone kid is the root itself when op is Blend).
inline Tree combineNodes(NodeType op, std::vector<Node> kids, double param = 0) {
  Tree t;
  if (kids.size() == 1 && op == NodeType::Blend) {
    kids[0].id = t.allocateId();
    t.put(kids[0]);
    t.setRoot(kids[0].id);
    return t;
  }
  Node o = makeNode(op);
  o.id = t.allocateId();
  if (op == NodeType::Ricci) o.n = param;
  if (op == NodeType::BoundedBlend) o.angle = param;
  for (Node& k : kids) {
    k.id = t.allocateId();
    o.children.push_back(k.id);
    t.put(k);
  }
  t.put(o);
  t.setRoot(o.id);
  t.checkInvariants();
  return t;
}

class TreeGen {
 public:
  explicit TreeGen(unsigned seed) : rng_(seed) {}

  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  Vec3 vec(double r) { return {uni(-r, r), uni(-r, r), uni(-r, r)}; }
  Vec3 unitVec() {
    for (;;) {
      Vec3 v = vec(1);
      double l = length(v);
      if (l > 0.2 && l <= 1) return v / l;
    }
  }
  std::mt19937& rng() { return rng_; }

  Node primitive() {
    static const NodeType kinds[] = {NodeType::Point, NodeType::Segment, NodeType::Disc,
                                     NodeType::Ring, NodeType::Polyline};
    Node n = makeNode(kinds[pick(5)]);
    n.radius = uni(0.4, 1.2);
    n.kernel = pick(3) == 0 ? Kernel::SoftObject : Kernel::Wyvill;
    n.center = vec(0.8);
    n.a = vec(0.8);
    n.b = n.a + vec(0.8);
    n.normal = unitVec();
    n.disc_radius = uni(0.1, 0.6);
    n.ring_radius = uni(0.2, 0.7);
    if (n.type == NodeType::Polyline) {
      int k = 2 + pick(4);
      Vec3 p = vec(0.8);
      for (int i = 0; i < k; ++i) n.points.push_back(p), p += vec(0.4);
    }
    if (pick(2)) n.color = Color{uni(0, 1), uni(0, 1), uni(0, 1)};
    return n;
  }

  std::optional<Transform> transform(bool allowNonUniform) {
    if (pick(3) != 0) return std::nullopt;
    Transform t;
    t.translate = vec(0.5);
    t.axis = unitVec();
    t.angle = uni(-180, 180);
    double s = uni(0.6, 1.5);
    t.scale = {s, s, s};
    if (allowNonUniform && pick(2)) t.scale = {uni(0.6, 1.5), uni(0.6, 1.5), uni(0.6, 1.5)};
    return t;
  }

  // Adds a random subtree under `parent` and returns its id.
  NodeId build(Tree& tree, int depth) {
    Node n;
    int r = pick(10);
    if (depth <= 0 || r < 4) {
      n = primitive();
    } else if (r < 8) {
      static const NodeType ops[] = {NodeType::Blend, NodeType::Union, NodeType::Intersection,
                                     NodeType::Difference, NodeType::Ricci, NodeType::BoundedBlend};
      n = makeNode(ops[pick(6)]);
      n.n = uni(1, 4);
      n.angle = uni(5, 45);
    } else {
      static const NodeType warps[] = {NodeType::Transform, NodeType::Twist, NodeType::Taper,
                                       NodeType::Bend, NodeType::Mirror};
      n = makeNode(warps[pick(5)]);
      n.axis = unitVec();
      n.direction = unitVec();
      if (n.type == NodeType::Mirror) {
        n.normal = unitVec();
        n.center = vec(0.5);
        n.mirror_blend = pick(2);
      }
      if (n.type == NodeType::Twist) n.rate = uni(-2, 2);
      if (n.type == NodeType::Taper) n.rate = uni(-0.4, 0.4);
      if (n.type == NodeType::Bend) {
        n.range_lo = uni(-1.5, 0);
        n.range_hi = uni(0.1, 1.5);
        n.rate = uni(-1, 1) * 3.0 / (n.range_hi - n.range_lo);
        if (std::abs(n.rate) > 0.8) n.rate = std::copysign(0.8, n.rate);
      }
    }
    n.transform = transform(true);
    n.id = tree.allocateId();
    NodeId id = n.id;
    NodeClass c = nodeClass(n.type);
    int kids = c == NodeClass::Primitive ? 0 : (c == NodeClass::Warp ? 1 : 1 + pick(3));
    for (int i = 0; i < kids; ++i) n.children.push_back(build(tree, depth - 1));
    tree.put(n);
    return id;
  }

  Tree tree(int depth) {
    Tree t;
    t.setRoot(build(t, depth));
    t.relink();
    t.checkInvariants();
    return t;
  }

 private:
  std::mt19937 rng_;
};

}  // namespace blot::test
