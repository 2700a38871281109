// Triangle meshes produced by the polygonizer: indexed, with per-vertex normals and colours,
// and the checks that tests and exporters rely on (watertight, manifold, orientation).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "blot/blobtree/math.h"

namespace blot::polygonize {

struct Vec3f {
  float x = 0, y = 0, z = 0;
  bool operator==(const Vec3f&) const = default;
};

// Vertex i lies at origin + positions[i] in world space. The origin is 0 for scenes near the
// world's origin; far out (a scene a million units away) it is near the scene, so that the
// float offsets keep their precision. Exporters, renderers and viewers add it back in double.
struct Mesh {
  blobtree::Vec3 origin{};
  std::vector<Vec3f> positions;  // world units, relative to origin
  std::vector<Vec3f> normals;    // unit, outward (empty or one per vertex)
  std::vector<Vec3f> colors;     // linear RGB in [0, 1] (empty or one per vertex)
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside

  std::size_t vertexCount() const { return positions.size(); }
  std::size_t triangleCount() const { return triangles.size(); }
  bool operator==(const Mesh&) const = default;
};

}  // namespace blot::polygonize
