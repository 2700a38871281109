// The marching-cubes case table, generated at start-up rather than typed in: for each of the
// 256 inside/outside patterns of a cube's corners, the triangles of the surface as triples of
// cube edges. Ambiguous faces (two diagonal corners inside, two outside) are resolved by
// always separating the inside corners (Montani, Scateni & Scopigno 1994), a rule that
// depends only on the face, so the two cubes sharing it agree and the mesh is watertight.
//
// Conventions: corner c = x + 2y + 4z for the unit offsets (x, y, z); edge e = 4 * axis + the
// two other coordinates of its lower corner (for axis 0: y + 2z; axis 1: x + 2z; axis 2:
// x + 2y). A corner is inside when its field value is >= the iso-value.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace blot::polygonize::detail {

struct McCase {
  std::vector<std::array<std::uint8_t, 3>> triangles;  // edges, counter-clockwise from outside
};

const std::array<McCase, 256>& mcTable();

// The two corners of an edge.
inline std::array<int, 2> edgeCorners(int e) {
  int axis = e / 4, rest = e % 4;
  int u = rest & 1, v = rest >> 1;
  int c0 = axis == 0 ? (u << 1) | (v << 2) : axis == 1 ? u | (v << 2) : u | (v << 1);
  return {c0, c0 | (1 << axis)};
}

}  // namespace blot::polygonize::detail
