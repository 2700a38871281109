#include "blot/view/surface_band.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "blot/blobtree/error.h"

namespace blot::view {

using blobtree::Box3;
using blobtree::Vec3;

SurfaceBand::SurfaceBand(const blobtree::Program& program, const Box3& bounds, double iso, int cells) {
  if (cells < 1 || cells > 1024) throw Error("a surface band has 1 to 1024 cells along its longest side");
  if (bounds.isEmpty()) return;
  const Vec3 size = bounds.hi - bounds.lo;
  h_ = std::max({size.x, size.y, size.z, 1e-30}) / cells;
  // A cell's worth of margin: the grid covers the bounds with whole cells.
  lo_ = bounds.lo - Vec3{0.5 * h_, 0.5 * h_, 0.5 * h_};
  for (int a = 0; a < 3; ++a) n_[a] = std::max(1, int(std::ceil(size[a] / h_)) + 1);
  cells_.assign(std::size_t(n_[0]) * std::size_t(n_[1]) * std::size_t(n_[2]), Cell::Empty);
  tbb::enumerable_thread_specific<blobtree::Workspace> workspaces;
  std::atomic<std::size_t> band{0};
  tbb::task_group tasks;
  // Classifies the cells [a, b) (index box): one interval over their union decides them all
  // when it can; otherwise the longest side is halved. Large boxes split into parallel tasks.
  auto classify = [&](auto&& self, std::array<int, 3> a, std::array<int, 3> b) -> void {
    const Box3 box{lo_ + Vec3{a[0] * h_, a[1] * h_, a[2] * h_}, lo_ + Vec3{b[0] * h_, b[1] * h_, b[2] * h_}};
    const auto [flo, fhi] = program.interval(box, workspaces.local());
    const bool empty = double(fhi) < iso, full = double(flo) >= iso;
    int axis = 0;
    for (int q = 1; q < 3; ++q)
      if (b[std::size_t(q)] - a[std::size_t(q)] > b[std::size_t(axis)] - a[std::size_t(axis)]) axis = q;
    if (empty || full || (b[0] - a[0] == 1 && b[1] - a[1] == 1 && b[2] - a[2] == 1)) {
      if (empty) return;  // cells start empty
      const Cell c = full ? Cell::Full : Cell::Band;
      for (int k = a[2]; k < b[2]; ++k)
        for (int j = a[1]; j < b[1]; ++j)
          for (int i = a[0]; i < b[0]; ++i)
            cells_[(std::size_t(k) * std::size_t(n_[1]) + std::size_t(j)) * std::size_t(n_[0]) + std::size_t(i)] = c;
      if (!full) ++band;
      return;
    }
    std::array<int, 3> mid = b, start = a;
    mid[std::size_t(axis)] = start[std::size_t(axis)] = (a[std::size_t(axis)] + b[std::size_t(axis)]) / 2;
    const long volume = long(b[0] - a[0]) * (b[1] - a[1]) * (b[2] - a[2]);
    if (volume > 4096) {
      tasks.run([&, a, mid] { self(self, a, mid); });
      tasks.run([&, start, b] { self(self, start, b); });
    } else {
      self(self, a, mid);
      self(self, start, b);
    }
  };
  tasks.run([&] { classify(classify, {0, 0, 0}, {n_[0], n_[1], n_[2]}); });
  tasks.wait();
  bandCells_ = band;
}

SurfaceBand::Cell SurfaceBand::at(const Vec3& p) const {
  int c[3];
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((p[a] - lo_[a]) / h_);
    if (!(f >= 0 && f < n_[a])) return Cell::Empty;
    c[a] = int(f);
  }
  return cell(c[0], c[1], c[2]);
}

void SurfaceBand::segments(const Vec3& o, const Vec3& d, double tmin, double tmax,
                           std::vector<std::pair<double, double>>& out) const {
  if (cells_.empty()) return;
  const Box3 grid{lo_, lo_ + Vec3{n_[0] * h_, n_[1] * h_, n_[2] * h_}};
  double t0 = tmin, t1 = tmax;
  if (!blobtree::clipRayToBox(o, d, grid, t0, t1) || !(t0 <= t1)) return;
  // Grid traversal (Amanatides and Woo, "A fast voxel traversal algorithm", 1987): from the
  // cell holding the entry point, step into the neighbour whose face the ray meets first.
  int c[3], step[3];
  double next[3], delta[3];
  const Vec3 p = o + d * t0;
  for (int a = 0; a < 3; ++a) {
    c[a] = std::clamp(int(std::floor((p[a] - lo_[a]) / h_)), 0, n_[a] - 1);
    if (d[a] > 0) {
      step[a] = 1, delta[a] = h_ / d[a], next[a] = (lo_[a] + (c[a] + 1) * h_ - o[a]) / d[a];
    } else if (d[a] < 0) {
      step[a] = -1, delta[a] = -h_ / d[a], next[a] = (lo_[a] + c[a] * h_ - o[a]) / d[a];
    } else {
      step[a] = 0, delta[a] = INFINITY, next[a] = INFINITY;
    }
  }
  double t = t0;
  const std::size_t first = out.size();  // this ray's segments start here
  // Cells by flat index: a step along an axis moves it by that axis's stride.
  const std::ptrdiff_t stride[3] = {1, n_[0], std::ptrdiff_t(n_[0]) * n_[1]};
  std::ptrdiff_t idx = c[0] + c[1] * stride[1] + c[2] * stride[2];
  for (;;) {
    const int axis = next[0] < next[1] ? (next[0] < next[2] ? 0 : 2) : (next[1] < next[2] ? 1 : 2);
    const double leave = std::min(next[axis], t1);
    const Cell here = cells_[std::size_t(idx)];
    // A full cell is reached only through the surface (or the ray starts in it): nothing
    // beyond it can be the first crossing.
    if (here == Cell::Full) return;
    if (here == Cell::Band) {
      if (out.size() > first && out.back().second >= t) out.back().second = leave;
      else out.push_back({t, leave});
    }
    if (next[axis] >= t1) return;
    t = next[axis];
    c[axis] += step[axis];
    if (c[axis] < 0 || c[axis] >= n_[axis]) return;
    idx += step[axis] * stride[axis];
    next[axis] += delta[axis];
  }
}

}  // namespace blot::view
