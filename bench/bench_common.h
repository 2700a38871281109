// Shared by the benchmarks (and make_blob64_scene, make_sketch40_scenes): the 64-blob shape,
// the 40 sketched or skeletal spheres, float point clouds, and near-surface point sampling.
#pragma once

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "blot/blobtree/node.h"
#include "blot/blobtree/program.h"

namespace blot::bench {

// Points as float structure-of-arrays.
struct Cloud {
  std::vector<float> x, y, z;
  std::size_t size() const { return x.size(); }
  blobtree::PointsSoA soa() const { return {x.data(), y.data(), z.data(), x.size()}; }
};

// `count` points whose field value lies in (lo, hi) (lo = 0, hi = 1.1: every point), by
// rejection from points uniform in `box` (std::mt19937 `seed`), filtered in batches of 2^16.
inline Cloud sampleCloud(const blobtree::Program& prog, const blobtree::Box3& box, std::size_t count,
                         unsigned seed, float lo = -1.f, float hi = 2.f) {
  Cloud out;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ux(float(box.lo.x), float(box.hi.x)), uy(float(box.lo.y), float(box.hi.y)),
      uz(float(box.lo.z), float(box.hi.z));
  blobtree::Workspace ws;
  while (out.size() < count) {
    Cloud cand;
    for (int i = 0; i < (1 << 16); ++i) cand.x.push_back(ux(rng)), cand.y.push_back(uy(rng)), cand.z.push_back(uz(rng));
    std::vector<float> v(cand.size());
    prog.evaluate(cand.soa(), {v.data()}, ws);
    for (std::size_t i = 0; i < cand.size() && out.size() < count; ++i)
      if (v[i] > lo && v[i] < hi) out.x.push_back(cand.x[i]), out.y.push_back(cand.y[i]), out.z.push_back(cand.z[i]);
  }
  return out;
}

// A tree whose root is an operator `op` named `name` over the given nodes (ids assigned here).
inline blobtree::Tree treeOf(blobtree::NodeType op, const std::string& name, std::vector<blobtree::Node> kids) {
  using namespace blot::blobtree;
  Tree t;
  Node root = makeNode(op);
  root.id = t.allocateId();
  root.name = name;
  for (Node& k : kids) {
    k.id = t.allocateId();
    root.children.push_back(k.id);
    t.put(std::move(k));
  }
  t.put(root);
  t.setRoot(root.id);
  t.relink();
  return t;
}

inline blobtree::Tree makeBlob64() {
  using namespace blot::blobtree;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Node> points;
  for (int i = 0; i < 64; ++i) {
    Node p = makeNode(NodeType::Point);
    p.radius = 0.5;
    double x = u(rng), y = u(rng), z = u(rng);  // in this order: argument order is unspecified
    p.center = {x, y, z};
    points.push_back(p);
  }
  return treeOf(NodeType::Blend, "64 blobs", std::move(points));
}

// Forty spheres blended, as a sketcher would draw them (circles inflated: `sketched`) or as
// point primitives (the skeletal model of the same shape): centres uniform in [-3, 3]^3 and
// radii r in [0.3, 0.6] from std::mt19937 seed 40 (x, y, z, r per sphere). The point's
// support radius r / t0 puts its surface at r; the inflation takes the same field radius, so
// both reach as far and mesh over the same lattice. Circles have 48 points.
inline blobtree::Tree makeSpheres40(bool sketched) {
  using namespace blot::blobtree;
  std::mt19937 rng(40);
  std::uniform_real_distribution<double> u(-3, 3), ur(0.3, 0.6);
  const double t0 = kernelIsoRadius(Kernel::Wyvill);
  std::vector<Node> spheres;
  for (int i = 0; i < 40; ++i) {
    const double x = u(rng), y = u(rng), z = u(rng), r = ur(rng);
    Node n = makeNode(sketched ? NodeType::Inflation : NodeType::Point);
    n.center = {x, y, z};
    n.radius = r / t0;
    if (sketched) {
      std::vector<Vec2> circle;
      for (int k = 0; k < 48; ++k) {
        const double a = 2 * std::numbers::pi * k / 48;
        circle.push_back({r * std::cos(a), r * std::sin(a)});
      }
      n.curve = {circle};
    }
    spheres.push_back(n);
  }
  return treeOf(NodeType::Blend, sketched ? "40 inflated circles" : "40 point spheres", std::move(spheres));
}

}  // namespace blot::bench
