// The 64-blob benchmark shape of issue 2, shared by the benchmarks and make_blob64_scene:
// a blend of 64 point primitives of radius 0.5, centres uniform in [-1, 1]^3
// (std::mt19937 seed 1, uniform_real_distribution<double>(-1, 1), x, y, z per centre).
#pragma once

#include <random>

#include "blot/blobtree/node.h"

namespace blot::bench {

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
