// Shared by the benchmarks (and make_blob64_scene): the 64-blob shape of issue 2, float point
// clouds, and near-surface point sampling.
#pragma once

#include <random>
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

inline blobtree::Tree makeBlob64() {
  using namespace blot::blobtree;
  Tree t;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  Node blend = makeNode(NodeType::Blend);
  blend.id = t.allocateId();
  blend.name = "64 blobs";
  for (int i = 0; i < 64; ++i) {
    Node p = makeNode(NodeType::Point);
    p.id = t.allocateId();
    p.radius = 0.5;
    double x = u(rng), y = u(rng), z = u(rng);  // in this order: argument order is unspecified
    p.center = {x, y, z};
    blend.children.push_back(p.id);
    t.put(p);
  }
  t.put(blend);
  t.setRoot(blend.id);
  t.relink();
  return t;
}

}  // namespace blot::bench
