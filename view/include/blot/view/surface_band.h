// Where a field's iso-surface can be: the cells of a uniform grid over the field's bounds,
// each classified by interval arithmetic on the compiled program (Program::interval) as
// wholly below the iso-value (empty), wholly at or above it (full), or neither (the band).
// A ray can cross the surface only inside band cells, so a tracer marches those and jumps
// over the rest: between two band cells a ray runs through empty cells only (an empty and a
// full cell cannot share a face, the field being continuous).
//
// Built by recursive subdivision of the grid's index box, so that the interval tests grow
// with the surface's area, not the volume (as the mesher's brick discovery).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "blot/blobtree/math.h"
#include "blot/blobtree/program.h"

namespace blot::view {

class SurfaceBand {
 public:
  // `cells` along the longest side of `bounds` (1..1024).
  SurfaceBand(const blobtree::Program& program, const blobtree::Box3& bounds, double iso, int cells = 64);

  enum class Cell : std::uint8_t { Empty, Band, Full };
  // The class of the cell holding p (empty outside the grid).
  Cell at(const blobtree::Vec3& p) const;

  // The parameter intervals within [tmin, tmax] over which the ray (unit direction) runs
  // through band cells, in order, touching cells merged, appended to `out`; up to the first
  // full cell (a ray gets there only through the surface, or starts inside).
  void segments(const blobtree::Vec3& origin, const blobtree::Vec3& dir, double tmin, double tmax,
                std::vector<std::pair<double, double>>& out) const;

  std::size_t bandCells() const { return bandCells_; }
  double cellSize() const { return h_; }

 private:
  Cell cell(int i, int j, int k) const { return cells_[(std::size_t(k) * std::size_t(n_[1]) + std::size_t(j)) * std::size_t(n_[0]) + std::size_t(i)]; }

  blobtree::Vec3 lo_{};
  double h_ = 1;
  int n_[3] = {0, 0, 0};
  std::vector<Cell> cells_;
  std::size_t bandCells_ = 0;
};

}  // namespace blot::view
