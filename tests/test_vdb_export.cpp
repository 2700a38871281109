// VDB export (polygonize/src/vdb_export.cpp): files are read back with OpenVDB's own reader
// and checked against the analytic level set of a point primitive (zero crossing at
// 0.4542 R, signs, values close to the signed distance, band completeness), the grid's name,
// class, transform and metadata, the narrow-band size, that Lipschitz culling finds the
// same grid as sampling every brick (bundled scenes), determinism across thread counts, and
// the error paths: bad resolution, empty scene, cancellation, unwritable paths (nothing is
// left behind).
#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Diagnostics.h>
#include <openvdb/tools/Interpolation.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/vdb_export.h"
#include "test_files.h"

namespace fs = std::filesystem;
using blot::Error;
using blot::blobtree::Tree;
using blot::blobtree::Vec3;
using blot::polygonize::buildVdbGrid;
using blot::polygonize::hasVdbExtension;
using blot::polygonize::VdbOptions;
using blot::polygonize::VdbStats;
using blot::polygonize::writeVdb;
using blot::test::TempDir;

namespace {

constexpr double kIsoT = 0.45418;  // sqrt(1 - 2^(-1/3)): Wyvill kernel's 0.5 at t = d / R

const Vec3 kCentre{0.1, -0.2, 0.3};

Tree pointTree(double radius, const Vec3& c = kCentre) {
  std::string text =
      R"({"format": "blot-scene", "version": 1, "root": {"type": "point", "center": [)" +
      std::to_string(c.x) + ", " + std::to_string(c.y) + ", " + std::to_string(c.z) +
      R"(], "radius": )" + std::to_string(radius) + "}}";
  return blot::blobtree::parseScene(text, "point.json").tree;
}

openvdb::FloatGrid::Ptr readGrid(const std::string& path, const std::string& name = "surface") {
  openvdb::initialize();
  openvdb::io::File file(path);
  file.open();
  openvdb::GridBase::Ptr base = file.readGrid(name);
  file.close();
  auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
  EXPECT_TRUE(grid) << "grid " << name << " is not a FloatGrid";
  return grid;
}

// Voxel by voxel: the same topology, the same active states and the same bits everywhere
// (leaf voxels and tiles, active and inactive).
void expectSameGrid(const openvdb::FloatGrid& a, const openvdb::FloatGrid& b) {
  ASSERT_EQ(a.activeVoxelCount(), b.activeVoxelCount());
  ASSERT_EQ(a.tree().leafCount(), b.tree().leafCount());
  EXPECT_TRUE(a.tree().hasSameTopology(b.tree()));
  EXPECT_EQ(a.background(), b.background());
  std::size_t checked = 0, mismatches = 0;
  auto acc = b.getConstAccessor();
  for (auto it = a.tree().cbeginValueAll(); it; ++it) {
    openvdb::Coord ijk = it.getCoord();
    float vb = acc.getValue(ijk);
    bool same = vb == *it && acc.isValueOn(ijk) == it.isValueOn();
    if (!same && mismatches++ < 5)
      ADD_FAILURE() << "voxel " << ijk << ": " << *it << " (on " << it.isValueOn() << ") vs " << vb
                    << " (on " << acc.isValueOn(ijk) << ")";
    ++checked;
  }
  EXPECT_EQ(mismatches, 0u) << "of " << checked;
}

std::vector<std::string> bundledScenes() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(fs::path(BLOT_SOURCE_DIR) / "scenes"))
    if (e.path().extension() == ".json") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(VdbExport, GridNameClassTransformAndMetadata) {
  TempDir dir("blot_vdb");
  const double R = 1.0;
  VdbOptions opt;
  opt.resolution = 64;
  opt.sourceScene = "point.json";
  std::string out = dir / "point.vdb";
  writeVdb(pointTree(R), out, opt);
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(blot::test::listDir(dir.path()), std::vector<std::string>{"point.vdb"});

  auto grid = readGrid(out);
  ASSERT_TRUE(grid);
  const double h = 2 * R / 64;
  EXPECT_EQ(grid->getName(), "surface");
  EXPECT_EQ(grid->getGridClass(), openvdb::GRID_LEVEL_SET);
  EXPECT_TRUE(grid->hasUniformVoxels());
  EXPECT_NEAR(grid->voxelSize()[0], h, 1e-12);
  EXPECT_TRUE(grid->transform().isLinear());
  // Voxel (i, j, k) is centred at (i, j, k) h.
  openvdb::Vec3d w = grid->indexToWorld(openvdb::Vec3d(3, -2, 5));
  EXPECT_NEAR(w[0], 3 * h, 1e-12);
  EXPECT_NEAR(w[1], -2 * h, 1e-12);
  EXPECT_NEAR(w[2], 5 * h, 1e-12);
  EXPECT_NEAR(grid->background(), 3 * h, 1e-6);
  EXPECT_GE(double(grid->background()), 3 * h);
  // OpenVDB's own level-set diagnostics, all nine checks (the last: |grad| close to 1 at
  // the zero crossings). An empty message means a valid narrow-band level set.
  EXPECT_EQ(openvdb::tools::checkLevelSet(*grid, 9), "");

  EXPECT_FALSE(grid->metaValue<std::string>("blot_version").empty());
  EXPECT_EQ(grid->metaValue<std::string>("source_scene"), "point.json");
  EXPECT_EQ(grid->metaValue<float>("iso_value"), 0.0f);
  EXPECT_EQ(grid->metaValue<float>("field_iso"), 0.5f);
  EXPECT_NE(grid->metaValue<std::string>("field_convention").find("level set"), std::string::npos);
  EXPECT_EQ(grid->metaValue<openvdb::Int32>("resolution"), 64);
  EXPECT_EQ(grid->metaValue<openvdb::Int32>("band_half_width"), 3);
  openvdb::Vec3d lo = grid->metaValue<openvdb::Vec3d>("bounds_min");
  openvdb::Vec3d hi = grid->metaValue<openvdb::Vec3d>("bounds_max");
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(lo[a], kCentre[a] - R, 1e-9);
    EXPECT_NEAR(hi[a], kCentre[a] + R, 1e-9);
  }
}

TEST(VdbExport, ZeroCrossingAtTheAnalyticRadius) {
  TempDir dir("blot_vdb");
  for (double R : {1.0, 2.5}) {
    for (int N : {32, 96}) {
      VdbOptions opt;
      opt.resolution = N;
      std::string out = dir / "r.vdb";
      writeVdb(pointTree(R), out, opt);
      auto grid = readGrid(out);
      ASSERT_TRUE(grid);
      const double h = 2 * R / N, r0 = kIsoT * R;
      openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*grid);
      auto at = [&](const Vec3& dirn, double r) {
        Vec3 p = kCentre + dirn * r;
        return double(sampler.wsSample(openvdb::Vec3d(p.x, p.y, p.z)));
      };
      // 26 directions: axes, face diagonals, body diagonals.
      double worst = 0;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            if (!dx && !dy && !dz) continue;
            Vec3 d = blot::blobtree::normalize(Vec3{double(dx), double(dy), double(dz)});
            double a = r0 - 2.5 * h, b = r0 + 2.5 * h;
            ASSERT_LT(at(d, a), 0) << "R " << R << " N " << N;
            ASSERT_GT(at(d, b), 0) << "R " << R << " N " << N;
            for (int it = 0; it < 60; ++it) {
              double m = 0.5 * (a + b);
              (at(d, m) < 0 ? a : b) = m;
            }
            worst = std::max(worst, std::fabs(0.5 * (a + b) - r0) / h);
          }
      EXPECT_LT(worst, 0.05) << "zero crossing off by " << worst << " voxels (R " << R << ", N "
                             << N << ")";
    }
  }
}

TEST(VdbExport, ValuesAreSignedDistancesInANarrowBand) {
  TempDir dir("blot_vdb");
  const double R = 1.0;
  const int N = 64;
  VdbOptions opt;
  opt.resolution = N;
  std::string out = dir / "p.vdb";
  writeVdb(pointTree(R), out, opt);
  auto grid = readGrid(out);
  ASSERT_TRUE(grid);
  const double h = 2 * R / N, r0 = kIsoT * R, bg = 3 * h;
  auto dist = [&](const openvdb::Coord& ijk) {
    Vec3 p{ijk.x() * h, ijk.y() * h, ijk.z() * h};
    return blot::blobtree::length(p - kCentre) - r0;
  };
  // Active voxels: right sign, close to the true signed distance, inside the band.
  double worst = 0;
  for (auto it = grid->tree().cbeginValueOn(); it; ++it) {
    ASSERT_TRUE(it.isVoxelValue());
    double d = dist(it.getCoord()), v = *it;
    EXPECT_LT(std::fabs(v), bg);
    if (std::fabs(d) > 1e-3 * h) {
      EXPECT_EQ(v < 0, d < 0) << it.getCoord();
    }
    worst = std::max(worst, std::fabs(v - d) / h);
  }
  EXPECT_LT(worst, 0.25) << "active values differ from the signed distance by " << worst
                         << " voxels";
  // Every voxel near the surface is active; every voxel far from it is not, and holds the
  // background with the right sign (inside: -background, also in tiles after the flood fill).
  auto acc = grid->getConstAccessor();
  const int lo = int(std::floor((-R - 0.5) / h)), hi = int(std::ceil((R + 0.5) / h));
  std::size_t nearCount = 0;
  for (int i = lo; i <= hi; ++i)
    for (int j = lo; j <= hi; ++j)
      for (int k = lo; k <= hi; ++k) {
        openvdb::Coord ijk(i, j, k);
        double d = dist(ijk);
        if (std::fabs(d) < 2.0 * h) {
          ++nearCount;
          EXPECT_TRUE(acc.isValueOn(ijk)) << ijk << " at distance " << d / h << " voxels";
        } else if (std::fabs(d) > 3.5 * h) {
          ASSERT_FALSE(acc.isValueOn(ijk)) << ijk << " at distance " << d / h << " voxels";
          ASSERT_EQ(acc.getValue(ijk), d < 0 ? -float(bg) : float(bg)) << ijk;
        }
      }
  EXPECT_GT(nearCount, 1000u);
  openvdb::Coord centre(int(std::lround(kCentre.x / h)), int(std::lround(kCentre.y / h)),
                        int(std::lround(kCentre.z / h)));
  EXPECT_EQ(acc.getValue(centre), -float(bg));
  EXPECT_EQ(acc.getValue(openvdb::Coord(1000, 0, 0)), float(bg));
}

TEST(VdbExport, OnlyANarrowBandIsSampledAndActive) {
  const double R = 1.0;
  for (int N : {128, 512}) {
    VdbOptions opt;
    opt.resolution = N;
    blot::polygonize::VdbGrid g = buildVdbGrid(pointTree(R), opt);
    const VdbStats& s = g.stats();
    const double h = 2 * R / N, r0 = kIsoT * R;
    // Area / voxel^2 * band width (2 * 3 voxels).
    double expected = 4 * M_PI * r0 * r0 / (h * h) * 6;
    EXPECT_GT(double(s.activeVoxels), 0.8 * expected) << N;
    EXPECT_LT(double(s.activeVoxels), 1.2 * expected) << N;
    EXPECT_GE(s.denseVoxels, std::uint64_t(N) * N * N);
    EXPECT_LT(s.activeVoxels * 20, s.denseVoxels) << N;
    // Sampling is sparse too: the field was evaluated at far fewer points than the dense box.
    EXPECT_LT(s.samples * 5, s.denseVoxels) << N << ": " << s.samples << " samples";
    EXPECT_EQ(s.samples, s.bricksSampled * 512);
    EXPECT_GT(s.intervalTests, 0u);
    EXPECT_LE(s.leaves, s.bricksSampled);
    EXPECT_NEAR(s.voxelSize, h, 1e-12);
    EXPECT_EQ(s.resolution, N);
  }
}

TEST(VdbExport, CullingGivesTheSameGridAsSamplingEveryBrick) {
  TempDir dir("blot_vdb");
  std::vector<std::string> scenes = bundledScenes();
  ASSERT_GE(scenes.size(), 5u);
  for (const std::string& path : scenes) {
    SCOPED_TRACE(path);
    Tree tree = blot::blobtree::loadScene(path).tree;
    if (tree.empty()) continue;
    VdbOptions opt;
    opt.resolution = 48;
    writeVdb(tree, dir / "culled.vdb", opt);
    opt.exhaustive = true;
    writeVdb(tree, dir / "all.vdb", opt);
    auto a = readGrid(dir / "culled.vdb"), b = readGrid(dir / "all.vdb");
    ASSERT_TRUE(a && b);
    EXPECT_GT(a->activeVoxelCount(), 0u);
    // Checks 1-8 (the Eikonal check 9 is for smooth shapes: thin blend necks and saturated
    // regions, where d is only a first-order estimate, do not meet it).
    EXPECT_EQ(openvdb::tools::checkLevelSet(*a, 8), "");
    expectSameGrid(*a, *b);
  }
}

TEST(VdbExport, DeterministicAcrossRunsAndThreadCounts) {
  TempDir dir("blot_vdb");
  Tree tree = blot::blobtree::loadScene(std::string(BLOT_SOURCE_DIR) + "/scenes/gremlin.json").tree;
  VdbOptions opt;
  opt.resolution = 96;
  writeVdb(tree, dir / "a.vdb", opt);
  writeVdb(tree, dir / "b.vdb", opt);
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    writeVdb(tree, dir / "c.vdb", opt);
  }
  auto a = readGrid(dir / "a.vdb"), b = readGrid(dir / "b.vdb"), c = readGrid(dir / "c.vdb");
  ASSERT_TRUE(a && b && c);
  expectSameGrid(*a, *b);
  expectSameGrid(*a, *c);
  EXPECT_EQ(a->metaValue<std::string>("field_convention"),
            c->metaValue<std::string>("field_convention"));
}

TEST(VdbExport, ProgressIsMonotoneAndCancellationWritesNothing) {
  TempDir dir("blot_vdb");
  Tree tree = pointTree(1.0);
  std::vector<double> seen;
  VdbOptions opt;
  opt.resolution = 128;
  opt.progress = [&](double f) {
    seen.push_back(f);
    return true;
  };
  writeVdb(tree, dir / "p.vdb", opt);
  ASSERT_GE(seen.size(), 3u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);

  for (double at : {0.0, 0.05, 0.5, 0.9}) {
    SCOPED_TRACE(at);
    opt.progress = [at](double f) { return f < at; };
    std::string out = dir / "cancelled.vdb";
    try {
      writeVdb(tree, out, opt);
      ADD_FAILURE() << "no exception";
    } catch (const Error& e) {
      EXPECT_EQ(e.message(), "cancelled");
    }
    EXPECT_FALSE(fs::exists(out));
  }
  EXPECT_EQ(blot::test::listDir(dir.path()), std::vector<std::string>{"p.vdb"});
}

TEST(VdbExport, UnwritablePathsThrowAndLeaveNothing) {
  TempDir dir("blot_vdb");
  Tree tree = pointTree(1.0);
  VdbOptions opt;
  opt.resolution = 16;
  blot::test::writeFile(dir.path() / "file.txt", "x");
  fs::create_directory(dir.path() / "taken.vdb");
  const std::vector<std::string> bad = {dir / "missing/out.vdb", dir / "file.txt/out.vdb",
                                        dir / "taken.vdb"};
  for (const std::string& out : bad) {
    SCOPED_TRACE(out);
    try {
      writeVdb(tree, out, opt);
      ADD_FAILURE() << "no exception";
    } catch (const Error& e) {
      EXPECT_EQ(e.location().file, out);
      EXPECT_NE(std::string(e.what()).find("cannot"), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(dir.path() / "missing"));
  EXPECT_TRUE(fs::is_empty(dir.path() / "taken.vdb"));
  // No temporary file is left next to the targets.
  EXPECT_EQ(blot::test::listDir(dir.path()), (std::vector<std::string>{"file.txt", "taken.vdb"}));
}

TEST(VdbExport, RejectsBadResolutionsAndEmptyScenes) {
  TempDir dir("blot_vdb");
  for (int N : {0, 7, 2049, -5}) {
    VdbOptions opt;
    opt.resolution = N;
    EXPECT_THROW(writeVdb(pointTree(1.0), dir / "x.vdb", opt), Error) << N;
  }
  VdbOptions opt;
  opt.resolution = 8;
  EXPECT_NO_THROW(buildVdbGrid(pointTree(1.0), opt));
  Tree empty;
  EXPECT_THROW(writeVdb(empty, dir / "x.vdb", opt), Error);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(VdbExport, ExtensionCheck) {
  EXPECT_TRUE(hasVdbExtension("a.vdb"));
  EXPECT_TRUE(hasVdbExtension("dir.x/b.VDB"));
  EXPECT_FALSE(hasVdbExtension("a.obj"));
  EXPECT_FALSE(hasVdbExtension("vdb"));
  EXPECT_FALSE(hasVdbExtension("a.vdb/"));
}
