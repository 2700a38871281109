#include "blot/polygonize/mesh_checks.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace blot::polygonize {

namespace {

struct Dsu {
  std::vector<std::uint32_t> p;
  explicit Dsu(std::size_t n) : p(n) { std::iota(p.begin(), p.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) { p[find(a)] = find(b); }
};

double triArea2(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
  double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
  double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  return std::sqrt(cx * cx + cy * cy + cz * cz);
}

}  // namespace

TopologyReport analyzeTopology(const Mesh& mesh) {
  TopologyReport r;
  r.faces = mesh.triangles.size();
  // Per undirected edge: how many triangles use it, and the net direction count.
  struct EdgeUse {
    int count = 0, forward = 0;
  };
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(mesh.triangles.size() * 2);
  std::vector<char> used(mesh.positions.size(), 0);
  Dsu dsu(mesh.positions.size());
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
        triArea2(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]) == 0)
      ++r.degenerateTriangles;
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = t[k], b = t[(k + 1) % 3];
      used[a] = 1;
      dsu.unite(a, b);
      std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      EdgeUse& e = edges[key];
      e.count++;
      e.forward += a < b ? 1 : -1;
    }
  }
  r.edges = edges.size();
  for (const auto& [k, e] : edges) {
    if (e.count == 1) ++r.boundaryEdges;
    if (e.count > 2) ++r.nonManifoldEdges;
    if (e.count == 2 && e.forward != 0) ++r.misorientedEdges;
  }
  std::size_t usedCount = 0;
  for (std::size_t i = 0; i < used.size(); ++i) {
    if (!used[i]) {
      ++r.unusedVertices;
      continue;
    }
    ++usedCount;
    if (dsu.find(std::uint32_t(i)) == i) ++r.components;
  }
  r.vertices = usedCount;
  r.euler = long(usedCount) - long(r.edges) + long(r.faces);
  return r;
}

double enclosedVolume(const Mesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3f &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    // a . (b x c) / 6 per triangle.
    v += (double(a.x) * (double(b.y) * c.z - double(b.z) * c.y) -
          double(a.y) * (double(b.x) * c.z - double(b.z) * c.x) +
          double(a.z) * (double(b.x) * c.y - double(b.y) * c.x)) / 6.0;
  }
  return v;
}

double surfaceArea(const Mesh& mesh) {
  double s = 0;
  for (const auto& t : mesh.triangles)
    s += 0.5 * triArea2(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
  return s;
}

}  // namespace blot::polygonize
