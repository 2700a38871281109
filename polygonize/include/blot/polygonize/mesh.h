// Triangle meshes produced by the polygonizer: indexed, with per-vertex normals and colours,
// and the checks that tests and exporters rely on (watertight, manifold, orientation).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace blot::polygonize {

struct Vec3f {
  float x = 0, y = 0, z = 0;
  bool operator==(const Vec3f&) const = default;
};

struct Mesh {
  std::vector<Vec3f> positions;  // world units
  std::vector<Vec3f> normals;    // unit, outward (empty or one per vertex)
  std::vector<Vec3f> colors;     // linear RGB in [0, 1] (empty or one per vertex)
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside

  std::size_t vertexCount() const { return positions.size(); }
  std::size_t triangleCount() const { return triangles.size(); }
  bool operator==(const Mesh&) const = default;
};

}  // namespace blot::polygonize
