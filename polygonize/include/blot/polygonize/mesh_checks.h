// Properties of a triangle mesh used by tests, benchmarks and `blot mesh`: edge manifoldness,
// watertightness, orientation consistency, components, Euler characteristic, volume, area.
#pragma once

#include <cstddef>

#include "blot/polygonize/mesh.h"

namespace blot::polygonize {

struct TopologyReport {
  std::size_t vertices = 0, edges = 0, faces = 0;
  std::size_t boundaryEdges = 0;       // used by one triangle
  std::size_t nonManifoldEdges = 0;    // used by more than two triangles
  std::size_t misorientedEdges = 0;    // two triangles traverse it in the same direction
  std::size_t degenerateTriangles = 0; // repeated vertex index or zero area
  std::size_t unusedVertices = 0;
  std::size_t components = 0;          // connected through shared edges
  long euler = 0;                      // V - E + F over used vertices

  bool watertight() const { return boundaryEdges == 0 && nonManifoldEdges == 0; }
  bool consistentlyOriented() const { return misorientedEdges == 0; }
  // Total genus of a closed orientable mesh: sum over components of (2 - chi_i) / 2.
  long genus() const { return (2 * long(components) - euler) / 2; }
};

TopologyReport analyzeTopology(const Mesh& mesh);
// Signed volume by the divergence theorem (positive for outward-facing triangles).
double enclosedVolume(const Mesh& mesh);
double surfaceArea(const Mesh& mesh);

}  // namespace blot::polygonize
