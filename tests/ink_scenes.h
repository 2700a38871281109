// Small scenes and options shared by the pen-and-ink tests.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "blot/blobtree/node.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"

namespace blot::npr::inktest {

// Point primitives (centre, radius) under a union; orthographic from +z with 200 px per unit
// in an 800 x 800 drawing, or the default perspective camera.
inline blobtree::Scene spheres(std::vector<std::pair<Vec3, double>> centresAndR, bool ortho = true) {
  blobtree::Scene s;
  blobtree::Node u = blobtree::makeNode(blobtree::NodeType::Union);
  u.id = 100;
  for (std::size_t i = 0; i < centresAndR.size(); ++i) {
    blobtree::Node p = blobtree::makeNode(blobtree::NodeType::Point);
    p.id = i + 1;
    p.center = centresAndR[i].first;
    p.radius = centresAndR[i].second;
    s.tree.put(p);
    u.children.push_back(p.id);
  }
  s.tree.put(u);
  s.tree.setRoot(100);
  s.tree.relink();
  if (ortho) {
    s.camera.projection = blobtree::Camera::Projection::Orthographic;
    s.camera.height = 4;  // 800 px high: 200 px per unit
  }
  return s;
}

// A segment primitive along x from -halfLength to +halfLength, seen like spheres().
inline blobtree::Scene tube(double halfLength, double radius) {
  blobtree::Scene s = spheres({{{0, 0, 0}, 1.0}});
  s.tree = blobtree::Tree{};
  blobtree::Node seg = blobtree::makeNode(blobtree::NodeType::Segment);
  seg.id = 1, seg.a = {-halfLength, 0, 0}, seg.b = {halfLength, 0, 0}, seg.radius = radius;
  s.tree.put(seg);
  s.tree.setRoot(1);
  s.tree.relink();
  return s;
}

// Silhouettes and creases only, 800 x 800 (the hatching tests turn hatching on).
inline InkOptions options() {
  InkOptions o;
  o.width = 800, o.height = 800;
  o.hatching = false;
  return o;
}

inline std::vector<Vec2> pointsOfKind(const InkDrawing& d, const std::string& kind) {
  std::vector<Vec2> out;
  for (const Stroke& st : d.strokes)
    if (st.kind == kind) out.insert(out.end(), st.points.begin(), st.points.end());
  return out;
}

}  // namespace blot::npr::inktest
