// A spatial hash of points on traced curves, answering "is any point within r of p?" — how
// the silhouette and crease tracers retire seeds a trace has passed and notice a trace
// running back onto itself.
#pragma once

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "blot/blobtree/math.h"

namespace blot::npr::detail {

class PointGrid {
 public:
  explicit PointGrid(double cell) : cell_(cell) {}
  void add(const blobtree::Vec3& p) { cells_[key(p)].push_back(p); }
  bool near(const blobtree::Vec3& p, double r) const {
    const int reach = int(std::ceil(r / cell_));
    const long long ix = coord(p.x), iy = coord(p.y), iz = coord(p.z);
    for (long long dx = -reach; dx <= reach; ++dx)
      for (long long dy = -reach; dy <= reach; ++dy)
        for (long long dz = -reach; dz <= reach; ++dz) {
          auto it = cells_.find(pack(ix + dx, iy + dy, iz + dz));
          if (it == cells_.end()) continue;
          for (const blobtree::Vec3& q : it->second)
            if (blobtree::length(q - p) < r) return true;
        }
    return false;
  }

 private:
  long long coord(double v) const { return (long long)std::floor(v / cell_); }
  // 21 bits per axis; distant cells may share a key, which only costs a distance test.
  static std::uint64_t pack(long long x, long long y, long long z) {
    return (std::uint64_t(x & 0x1fffff) << 42) | (std::uint64_t(y & 0x1fffff) << 21) | std::uint64_t(z & 0x1fffff);
  }
  std::uint64_t key(const blobtree::Vec3& p) const { return pack(coord(p.x), coord(p.y), coord(p.z)); }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<blobtree::Vec3>> cells_;
};

}  // namespace blot::npr::detail
