// OpenVDB export of a BlobTree field as a narrow-band level set (see vdb_export.h for the
// value convention and the metadata). The only file of the module that includes OpenVDB.
//
// Pipeline:
//   1. voxel size h = longest side of the bounds / N; voxel (i, j, k) is centred at (i, j, k) h;
//      the voxels that matter are those whose centres lie in the scene's bounds (the field
//      is 0 outside, where d = +infinity, so no voxel outside can be active);
//   2. culling octree: 128^3 blocks aligned to multiples of 128, halved down to 8^3 bricks
//      aligned like OpenVDB's leaf nodes. A block is dropped when Program::interval proves
//      that the surface passes nowhere within the band's half width of its voxel centres;
//   3. each surviving brick: 512 values and gradients in one Program::evaluateInBox call
//   (per-thread
//      workspace, TBB parallel over bricks); a brick with an active voxel becomes a leaf;
//   4. the leaves are added to the tree serially in brick order (deterministic), then
//      OpenVDB's signed flood fill (levels >= 1 only: leaf values come from the field) gives
//      the tiles inside the surface the value -background.
#include "blot/polygonize/vdb_export.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "blot/blobtree/error.h"
#include "blot/blobtree/output.h"
#include "blot/blobtree/program.h"

#ifndef BLOT_VERSION_STRING
#define BLOT_VERSION_STRING "unknown"
#endif

namespace blot::polygonize {

using blobtree::Box3;
using blobtree::FieldSoA;
using blobtree::PointsSoA;
using blobtree::Program;
using blobtree::Vec3;

struct VdbGrid::Impl {
  openvdb::FloatGrid::Ptr grid;
  VdbStats stats;
};

VdbGrid::VdbGrid() : impl_(std::make_unique<Impl>()) {}
VdbGrid::~VdbGrid() = default;
VdbGrid::VdbGrid(VdbGrid&&) noexcept = default;
VdbGrid& VdbGrid::operator=(VdbGrid&&) noexcept = default;

const VdbStats& VdbGrid::stats() const {
  static const VdbStats kNone;
  return impl_ ? impl_->stats : kNone;
}

std::shared_ptr<const void> VdbGrid::openvdbGrid() const {
  if (!impl_) return nullptr;
  return std::static_pointer_cast<const void>(openvdb::FloatGrid::ConstPtr(impl_->grid));
}

namespace {

constexpr int kLeafDim = 8;     // OpenVDB FloatTree leaf: 8^3 voxels
constexpr int kTopBlock = 128;  // first level of the culling octree (a lower internal node)
constexpr const char* kConvention =
    "OpenVDB level set: value = (0.5 - f) / |grad f|, a first-order signed distance to the "
    "Blot surface f = 0.5 in world units, negative inside (f > 0.5); active only where "
    "|value| < background = band_half_width voxels; clamped to -+background elsewhere";

int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
int floorTo(int a, int b) { return floorDiv(a, b) * b; }

// A cube of the culling octree: voxel indices origin .. origin + size - 1 on each axis.
struct Block {
  std::array<int, 3> origin;
  int size;
};

class Builder {
 public:
  Builder(const blobtree::Tree& tree, const VdbOptions& opt) : opt_(opt) {
    if (opt.resolution < kVdbMinResolution || opt.resolution > kVdbMaxResolution)
      throw Error("the resolution must be between " + std::to_string(kVdbMinResolution) + " and " +
                  std::to_string(kVdbMaxResolution) + " voxels (got " +
                  std::to_string(opt.resolution) + ")");
    if (opt.gridName.empty()) throw Error("the VDB grid name must not be empty");
    bounds_ = tree.worldBounds();
    if (bounds_.isEmpty())
      throw Error("the scene is empty (its field is 0 everywhere): there is no surface to export");
    Vec3 ext = bounds_.hi - bounds_.lo;
    double longest = std::max({ext.x, ext.y, ext.z});
    if (!(longest > 0) || !std::isfinite(longest))
      throw Error("the scene's bounds are degenerate; cannot choose a voxel size");
    h_ = longest / opt.resolution;
    // The background is stored as a float: round it up so that it is never less than
    // kVdbHalfWidth voxels (OpenVDB's level-set checks compare background / voxel size).
    float bgf = float(kVdbHalfWidth * h_);
    if (double(bgf) < kVdbHalfWidth * h_) bgf = std::nextafter(bgf, INFINITY);
    bg_ = double(bgf);
    program_ = Program::compile(tree);
    for (int a = 0; a < 3; ++a) {
      // Voxel centres inside the bounds; clamp in double before converting to int.
      double lo = std::ceil(bounds_.lo[a] / h_), hi = std::floor(bounds_.hi[a] / h_);
      constexpr double kLim = 1 << 28;
      if (!(std::fabs(lo) < kLim && std::fabs(hi) < kLim))
        throw Error(
            "the scene's bounds are too far from the origin for a VDB grid at this "
            "resolution");
      imin_[a] = int(lo);
      imax_[a] = int(hi);
    }
    stats_.resolution = opt.resolution;
    stats_.voxelSize = h_;
    stats_.background = bg_;
    stats_.bounds = bounds_;
    stats_.indexMin = imin_;
    stats_.indexMax = imax_;
    stats_.denseVoxels = 1;
    for (int a = 0; a < 3; ++a)
      stats_.denseVoxels *= imax_[a] >= imin_[a] ? std::uint64_t(imax_[a] - imin_[a] + 1) : 0;
  }

  std::unique_ptr<VdbGrid::Impl> build() {
    openvdb::initialize();
    report(0);
    std::vector<Block> bricks = findBricks();
    report(kCoarseShare);
    std::vector<std::unique_ptr<openvdb::FloatTree::LeafNodeType>> leaves = sampleBricks(bricks);

    auto grid = openvdb::FloatGrid::create(float(bg_));
    openvdb::FloatTree& t = grid->tree();
    for (auto& leaf : leaves) {
      if (!leaf) continue;
      ++stats_.leaves;
      stats_.activeVoxels += leaf->onVoxelCount();
      t.addLeaf(leaf.release());
    }
    // Tiles between the leaves take the sign of their neighbours (-background inside).
    // Leaves keep the values computed from the field (minLevel 1).
    openvdb::tools::signedFloodFill(t, /*threaded=*/true, /*grainSize=*/1, /*minLevel=*/1);
    describe(*grid);
    report(1);

    auto out = std::make_unique<VdbGrid::Impl>();
    out->grid = grid;
    out->stats = stats_;
    return out;
  }

 private:
  static constexpr double kCoarseShare = 0.1;  // progress fraction of the culling pass

  void report(double fraction) const {
    if (opt_.progress && !opt_.progress(std::clamp(fraction, 0.0, 1.0))) throw Error("cancelled");
  }

  // The part of a block inside the index box of the bounds; false if none.
  bool clip(const Block& b, std::array<int, 3>& lo, std::array<int, 3>& hi) const {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(b.origin[a], imin_[a]);
      hi[a] = std::min(b.origin[a] + b.size - 1, imax_[a]);
      if (lo[a] > hi[a]) return false;
    }
    return true;
  }

  // The bricks (8^3, leaf-aligned) that may hold a voxel with |d| < background.
  std::vector<Block> findBricks() {
    std::vector<Block> level;
    for (int a = 0; a < 3; ++a)
      if (imin_[a] > imax_[a]) return {};
    // Exhaustive (testing): every brick of the bounds goes straight to the brick-level test.
    const int top = opt_.exhaustive ? kLeafDim : kTopBlock;
    for (int x = floorTo(imin_[0], top); x <= imax_[0]; x += top)
      for (int y = floorTo(imin_[1], top); y <= imax_[1]; y += top)
        for (int z = floorTo(imin_[2], top); z <= imax_[2]; z += top)
          level.push_back(Block{{x, y, z}, top});
    // Levels 128, 64, 32, 16, 8.
    const int levels = 5;
    for (int li = 0;; ++li) {
      std::vector<char> keep = cull(level);
      std::vector<Block> next;
      for (std::size_t i = 0; i < level.size(); ++i) {
        if (!keep[i]) continue;
        const Block& b = level[i];
        if (b.size == kLeafDim) {
          next.push_back(b);
          continue;
        }
        int hs = b.size / 2;
        for (int c = 0; c < 8; ++c) {
          Block k{{b.origin[0] + ((c >> 2) & 1) * hs, b.origin[1] + ((c >> 1) & 1) * hs,
                   b.origin[2] + (c & 1) * hs},
                  hs};
          std::array<int, 3> lo{}, hi{};
          if (clip(k, lo, hi)) next.push_back(k);
        }
      }
      bool done = level.empty() || level.front().size == kLeafDim;
      level = std::move(next);
      report(kCoarseShare * double(std::min(li + 1, levels)) / levels);
      if (done) break;
    }
    return level;
  }

  // World box of a block's voxel centres (clipped to the index box of the bounds).
  Box3 centreBox(const Block& b) const {
    std::array<int, 3> lo{}, hi{};
    clip(b, lo, hi);  // blocks are only queued when they meet the index box
    return Box3{{lo[0] * h_, lo[1] * h_, lo[2] * h_}, {hi[0] * h_, hi[1] * h_, hi[2] * h_}};
  }

  // keep[i] = 1 when the surface may pass within the band's half width of a voxel centre of
  // block i: the field's interval over the centres' box grown by the half width holds 0.5.
  // Boxes of sub-blocks are contained in their parent's, so a dropped block's bricks would
  // all fail this test themselves.
  std::vector<char> cull(const std::vector<Block>& blocks) {
    std::vector<char> keep(blocks.size());
    tbb::enumerable_thread_specific<blobtree::Workspace> workspaces;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.size(), 16), [&](const auto& r) {
      blobtree::Workspace& ws = workspaces.local();
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        auto [flo, fhi] = program_.interval(centreBox(blocks[i]).grown(bg_ * (1 + 1e-6)), ws);
        keep[i] = flo <= 0.5f && fhi >= 0.5f;
      }
    });
    stats_.intervalTests += blocks.size();
    return keep;
  }

  // Full-resolution samples of the candidate bricks; null entries for bricks without an
  // active voxel. Work runs in chunks so that progress and cancellation stay on this thread.
  std::vector<std::unique_ptr<openvdb::FloatTree::LeafNodeType>> sampleBricks(
      const std::vector<Block>& bricks) {
    using Leaf = openvdb::FloatTree::LeafNodeType;
    static_assert(Leaf::DIM == kLeafDim);
    std::vector<std::unique_ptr<Leaf>> leaves(bricks.size());
    stats_.bricksSampled = bricks.size();
    struct Scratch {
      blobtree::Workspace ws;
      std::vector<float> x, y, z, v, gx, gy, gz;
      Scratch()
          : x(Leaf::SIZE),
            y(Leaf::SIZE),
            z(Leaf::SIZE),
            v(Leaf::SIZE),
            gx(Leaf::SIZE),
            gy(Leaf::SIZE),
            gz(Leaf::SIZE) {}
    };
    tbb::enumerable_thread_specific<Scratch> scratch;
    const float bg = float(bg_);
    auto sampleOne = [&](std::size_t bi) {
      Scratch& s = scratch.local();
      const Block& b = bricks[bi];
      for (openvdb::Index off = 0; off < Leaf::SIZE; ++off) {
        openvdb::Coord ijk = Leaf::offsetToLocalCoord(off);
        s.x[off] = float(double(b.origin[0] + ijk[0]) * h_);
        s.y[off] = float(double(b.origin[1] + ijk[1]) * h_);
        s.z[off] = float(double(b.origin[2] + ijk[2]) * h_);
      }
      program_.evaluateInBox(
          PointsSoA{s.x.data(), s.y.data(), s.z.data(), Leaf::SIZE},
          FieldSoA{s.v.data(), s.gx.data(), s.gy.data(), s.gz.data()},
          Box3{{b.origin[0] * h_, b.origin[1] * h_, b.origin[2] * h_},
               {(b.origin[0] + kLeafDim - 1) * h_, (b.origin[1] + kLeafDim - 1) * h_,
                (b.origin[2] + kLeafDim - 1) * h_}},
          s.ws);
      auto leaf =
          std::make_unique<Leaf>(openvdb::Coord(b.origin[0], b.origin[1], b.origin[2]), bg, false);
      bool any = false;
      for (openvdb::Index off = 0; off < Leaf::SIZE; ++off) {
        double sv = 0.5 - double(s.v[off]);
        double g = std::sqrt(double(s.gx[off]) * s.gx[off] + double(s.gy[off]) * s.gy[off] +
                             double(s.gz[off]) * s.gz[off]);
        if (std::fabs(sv) < bg_ * g) {
          leaf->setValueOn(off, float(sv / g));
          any = true;
        } else {
          leaf->setValueOnly(off, sv < 0 ? -bg : bg);
        }
      }
      if (any) leaves[bi] = std::move(leaf);
    };
    const std::size_t chunks = std::clamp<std::size_t>(bricks.size() / 64, 1, 100);
    for (std::size_t c = 0; c < chunks; ++c) {
      std::size_t b0 = bricks.size() * c / chunks, b1 = bricks.size() * (c + 1) / chunks;
      tbb::parallel_for(tbb::blocked_range<std::size_t>(b0, b1), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) sampleOne(i);
      });
      report(kCoarseShare + (0.99 - kCoarseShare) * double(c + 1) / double(chunks));
    }
    stats_.samples = bricks.size() * Leaf::SIZE;
    return leaves;
  }

  void describe(openvdb::FloatGrid& grid) const {
    grid.setName(opt_.gridName);
    grid.setGridClass(openvdb::GRID_LEVEL_SET);
    grid.setTransform(openvdb::math::Transform::createLinearTransform(h_));
    grid.setSaveFloatAsHalf(false);
    grid.setCreator(std::string("blot ") + BLOT_VERSION_STRING);
    grid.insertMeta("blot_version", openvdb::StringMetadata(BLOT_VERSION_STRING));
    grid.insertMeta("source_scene", openvdb::StringMetadata(opt_.sourceScene));
    grid.insertMeta("iso_value", openvdb::FloatMetadata(0.0f));
    grid.insertMeta("field_iso", openvdb::FloatMetadata(0.5f));
    grid.insertMeta("field_convention", openvdb::StringMetadata(kConvention));
    grid.insertMeta("resolution", openvdb::Int32Metadata(opt_.resolution));
    grid.insertMeta("band_half_width", openvdb::Int32Metadata(kVdbHalfWidth));
    grid.insertMeta("bounds_min", openvdb::Vec3DMetadata(
                                      openvdb::Vec3d(bounds_.lo.x, bounds_.lo.y, bounds_.lo.z)));
    grid.insertMeta("bounds_max", openvdb::Vec3DMetadata(
                                      openvdb::Vec3d(bounds_.hi.x, bounds_.hi.y, bounds_.hi.z)));
  }

  const VdbOptions& opt_;
  Program program_;
  Box3 bounds_;
  double h_ = 0, bg_ = 0;
  std::array<int, 3> imin_{}, imax_{};
  VdbStats stats_;
};

}  // namespace

VdbGrid buildVdbGrid(const blobtree::Tree& tree, const VdbOptions& opt) {
  VdbGrid out;
  out.impl_ = Builder(tree, opt).build();
  return out;
}

void VdbGrid::write(const std::string& path) const {
  if (!impl_ || !impl_->grid) throw Error("no grid to write", FileLoc{path});
  openvdb::initialize();
  const openvdb::FloatGrid& grid = *impl_->grid;
  blobtree::writeFileAtomicWith(
      path,
      [&](const std::string& tmp) {
        try {
          openvdb::io::File file(tmp);
          file.write(openvdb::GridCPtrVec{impl_->grid});
          file.close();
        } catch (const std::exception& e) {
          throw Error(std::string("cannot write: ") + e.what(), FileLoc{path});
        }
      },
      // OpenVDB's stream writer does not report failed writes (a full disk leaves a cut-off
      // file and no error), so the file is read back before it replaces the target: the
      // grid must come back whole, with the same voxels.
      [&](const std::string& tmp) {
        try {
          openvdb::io::File file(tmp);
          file.open(false);
          openvdb::GridBase::Ptr back = file.readGrid(grid.getName());
          file.close();
          auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(back);
          if (!fg || fg->activeVoxelCount() != grid.activeVoxelCount() ||
              fg->tree().leafCount() != grid.tree().leafCount())
            throw Error("cannot write: the file read back differs from the grid (is the disk full?)",
                        FileLoc{path});
        } catch (const Error&) {
          throw;
        } catch (const std::exception& e) {
          throw Error(std::string("cannot write: the written file does not read back (is the disk full?): ") +
                          e.what(),
                      FileLoc{path});
        }
      });
}

void writeVdb(const blobtree::Tree& tree, const std::string& path, const VdbOptions& opt) {
  VdbOptions o = opt;
  if (opt.progress) o.progress = [&opt](double f) { return opt.progress(0.95 * f); };
  VdbGrid grid = buildVdbGrid(tree, o);
  grid.write(path);
  // The file is in place: this last call only reports completion (it cannot cancel).
  if (opt.progress) (void)opt.progress(1.0);
}

bool hasVdbExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".vdb";
}

}  // namespace blot::polygonize
