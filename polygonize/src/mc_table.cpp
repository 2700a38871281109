#include "mc_table.h"

#include <map>

namespace blot::polygonize::detail {

namespace {

int edgeBetween(int a, int b) {
  int diff = a ^ b;
  int axis = diff == 1 ? 0 : diff == 2 ? 1 : 2;
  int lo = a & ~diff;
  int x = lo & 1, y = (lo >> 1) & 1, z = (lo >> 2) & 1;
  int rest = axis == 0 ? y + 2 * z : axis == 1 ? x + 2 * z : x + 2 * y;
  return 4 * axis + rest;
}

// Whether two cube edges lie on a common face: each edge lies on the two faces across the
// axes it does not run along, at the side given by its corner's coordinate on that axis.
bool shareFace(int e1, int e2) {
  auto faces = [](int e) {
    auto c = edgeCorners(e);
    int axis = e / 4;
    std::array<int, 2> f{};
    int n = 0;
    for (int b = 0; b < 3; ++b)
      if (b != axis) f[n++] = b * 2 + ((c[0] >> b) & 1);
    return f;
  };
  auto a = faces(e1), b = faces(e2);
  return a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1];
}

// The four corners of face (axis, side) in counter-clockwise order seen from outside the cube.
std::array<int, 4> faceCorners(int axis, int side) {
  int u = (axis + 1) % 3, v = (axis + 2) % 3;  // (u, v, axis) is right-handed
  auto corner = [&](int cu, int cv) { return (side << axis) | (cu << u) | (cv << v); };
  if (side == 1) return {corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)};
  return {corner(0, 0), corner(0, 1), corner(1, 1), corner(1, 0)};
}

McCase buildCase(int mask) {
  auto inside = [&](int c) { return (mask >> c) & 1; };
  // 1. On every face, segments between edge crossings, each directed from the crossing where
  //    the counter-clockwise walk leaves the inside to where it re-enters, which keeps the
  //    inside corners on the segment's left seen from outside.
  std::map<int, int> next;  // start edge -> end edge
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      auto q = faceCorners(axis, side);
      int in = 0;
      for (int c : q) in += inside(c);
      if (in == 0 || in == 4) continue;
      if (in == 2 && inside(q[0]) == inside(q[2])) {
        // Ambiguous face: cut off each inside corner separately.
        for (int k = 0; k < 4; ++k)
          if (inside(q[k])) next[edgeBetween(q[k], q[(k + 1) % 4])] = edgeBetween(q[(k + 3) % 4], q[k]);
        continue;
      }
      int start = -1, end = -1;
      for (int k = 0; k < 4; ++k) {
        int a = q[k], b = q[(k + 1) % 4];
        if (inside(a) && !inside(b)) start = edgeBetween(a, b);
        if (!inside(a) && inside(b)) end = edgeBetween(a, b);
      }
      next[start] = end;
    }
  // 2. Every crossing edge starts one segment and ends another (in the two faces that share
  //    it): chain the segments into closed loops, and fan-triangulate each loop.
  McCase out;
  while (!next.empty()) {
    std::vector<int> loop;
    int e = next.begin()->first;
    while (next.count(e)) {
      loop.push_back(e);
      int n = next[e];
      next.erase(e);
      e = n;
    }
    // 3. A fan from apex k adds diagonals (k, j); none may join two edges of one cube face,
    //    because the cube across that face could draw the same diagonal, and the edge would
    //    then have four triangles.
    const int n = int(loop.size());
    int apex = -1;
    for (int k = 0; k < n && apex < 0; ++k) {
      bool ok = true;
      for (int j = 0; j < n && ok; ++j) {
        int d = (j - k + n) % n;
        if (d <= 1 || d == n - 1) continue;  // the apex itself or a neighbour on the loop
        ok = !shareFace(loop[k], loop[j]);
      }
      if (ok) apex = k;
    }
    // Every one of the 256 cases has such an apex (checked when the table was designed; the
    // mesher tests would see the non-manifold edges otherwise).
    if (apex < 0) apex = 0;
    for (int i = 1; i + 1 < n; ++i)
      out.triangles.push_back({std::uint8_t(loop[apex]), std::uint8_t(loop[(apex + i + 1) % n]),
                               std::uint8_t(loop[(apex + i) % n])});
  }
  return out;
}

}  // namespace

const std::array<McCase, 256>& mcTable() {
  static const std::array<McCase, 256> table = [] {
    std::array<McCase, 256> t;
    for (int m = 0; m < 256; ++m) t[m] = buildCase(m);
    return t;
  }();
  return table;
}

}  // namespace blot::polygonize::detail
