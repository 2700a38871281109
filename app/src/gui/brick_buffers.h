// The modeler's mesh as the GPU holds it: one vertex and one index buffer in which every
// brick of the mesher has its own range, so an incremental re-mesh rewrites and uploads only
// the changed bricks' ranges (the UI thread never copies the whole mesh).
//
// This is the CPU side, without GL: MeshView uploads the ranges it reports and draws the
// live ranges (draws()). A brick's range has room to grow (a quarter more than its first
// size); a piece that outgrows it moves to the end, and its old range is no longer drawn.
// When unused room is more than the used part, or on a full mesh, the layout is rebuilt
// compactly and the whole buffers are uploaded.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "blot/polygonize/mesher.h"

namespace blot::app::gui {

// What changed in the mesh, brick by brick, as the mesh worker hands it to the UI thread.
struct MeshPieces {
  bool all = false;           // replaces every piece held (a new lattice or a first mesh)
  blobtree::Vec3 origin{};    // of the pieces' positions (one per lattice)
  // Changed or new pieces (Mesher::piece); null: the brick holds no surface any more.
  std::map<polygonize::Mesher::BrickKey, std::shared_ptr<const polygonize::Mesh>> pieces;

  // The pieces of the mesher's last remesh() or update() (Mesher::changes).
  static MeshPieces changedIn(const polygonize::Mesher& mesher);
  // The whole mesh as one piece (a mesh not made brick by brick).
  static MeshPieces whole(const polygonize::Mesh& mesh);
  // This followed by `newer`: newer pieces replace older ones of the same brick, and a newer
  // `all` replaces everything.
  void merge(MeshPieces&& newer);
};

class BrickBuffers {
 public:
  static constexpr int kFloatsPerVertex = 9;  // position, normal, colour

  struct Range {
    std::size_t begin = 0, end = 0;  // elements (floats or indices)
  };

  // Applies the pieces and records which element ranges changed.
  void apply(const MeshPieces& pieces);

  const std::vector<float>& vertices() const { return vertices_; }
  const std::vector<std::uint32_t>& indices() const { return indices_; }
  const blobtree::Vec3& origin() const { return origin_; }
  // The last apply() rebuilt the layout: upload both buffers whole.
  bool rebuilt() const { return rebuilt_; }
  // Otherwise, what it changed (sorted, disjoint).
  const std::vector<Range>& vertexRanges() const { return vertexRanges_; }
  const std::vector<Range>& indexRanges() const { return indexRanges_; }
  std::size_t triangles() const { return triangles_; }
  std::size_t bricks() const { return slots_.size(); }
  // What to draw: runs of indices (first index, count), in buffer order.
  const std::vector<std::size_t>& drawFirst() const { return drawFirst_; }
  const std::vector<std::size_t>& drawCount() const { return drawCount_; }

 private:
  struct Slot {
    std::size_t vBase = 0, vCap = 0, iBase = 0, iCap = 0;  // in vertices and in indices
    std::size_t triangles = 0;
  };
  void write(Slot& slot, const polygonize::Mesh& piece);
  Slot allocate(std::size_t vertices, std::size_t indices);
  void compact();

  blobtree::Vec3 origin_{};
  std::map<polygonize::Mesher::BrickKey, Slot> slots_;
  std::vector<float> vertices_;
  std::vector<std::uint32_t> indices_;
  std::size_t triangles_ = 0;
  bool rebuilt_ = false;
  std::vector<Range> vertexRanges_, indexRanges_;
  std::vector<std::size_t> drawFirst_, drawCount_;
};

}  // namespace blot::app::gui
