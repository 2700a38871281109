// Mesh export (polygonize/src/export.cpp): every format is written and read back with the
// independent readers of mesh_readers.h, and compared with the mesh it came from: counts,
// positions (exact: OBJ prints round-trip digits, the binary formats copy the bits), normals,
// colours (sRGB in OBJ and PLY, linear in glTF), triangle indices and winding, the glTF
// structure rules (min/max, chunk and accessor alignment, byte lengths), empty meshes, and
// writeMesh's extension handling and atomic, all-or-nothing output.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "blot/blobtree/error.h"
#include "test_files.h"
#include "blot/blobtree/json.h"
#include "blot/polygonize/export.h"
#include "blot/polygonize/mesh.h"
#include "blot/polygonize/mesh_checks.h"
#include "mesh_readers.h"

namespace fs = std::filesystem;
namespace json = blot::json;
using blot::Error;
using blot::polygonize::encodeMesh;
using blot::polygonize::Mesh;
using blot::polygonize::MeshFormat;
using blot::polygonize::meshFormatFromPath;
using blot::polygonize::Vec3f;
using blot::polygonize::writeMesh;
using blot::test::Triangle;

namespace {

using blot::test::listDir;
using blot::test::readFile;
using blot::test::TempDir;
using blot::test::writeFile;

constexpr MeshFormat kAllFormats[] = {MeshFormat::Obj, MeshFormat::Ply, MeshFormat::Stl,
                                      MeshFormat::Glb};

// ---- Fixtures --------------------------------------------------------------------------------

Vec3f normalized(Vec3f v) {
  double l = std::sqrt(double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z);
  return {float(v.x / l), float(v.y / l), float(v.z / l)};
}

// A regular tetrahedron with outward unit normals and colours that exercise the sRGB curve:
// both ends, the linear segment, its knee and the clamping of out-of-range values.
Mesh tetrahedron() {
  Mesh m;
  m.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  for (const Vec3f& p : m.positions) m.normals.push_back(normalized(p));
  m.colors = {{0.0f, 1.0f, 0.5f}, {0.0031308f, 0.002f, 0.8f}, {0.25f, 0.75f, 0.1f},
              {0.9999f, 0.0001f, 0.42f}};
  m.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  return m;
}

// An octahedron stretched and moved off the origin, so no coordinate is trivial; normals along
// the axes, a colour per vertex.
Mesh octahedron() {
  const Vec3f scale{0.7f, 1.3f, 2.1f}, offset{0.1f, -0.25f, 3.0f};
  Mesh m;
  const Vec3f axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int i = 0; i < 6; ++i) {
    const Vec3f& a = axes[i];
    m.positions.push_back({a.x * scale.x + offset.x, a.y * scale.y + offset.y, a.z * scale.z + offset.z});
    m.colors.push_back({0.1f * float(i), 1.0f - 0.15f * float(i), 0.33f});
  }
  // Normals of the stretched shape: the axis directions are still the vertex normals' limits,
  // any unit vector will do for the export; take the gradient of the ellipsoid.
  for (int i = 0; i < 6; ++i) {
    const Vec3f& a = axes[i];
    m.normals.push_back(normalized({a.x / scale.x, a.y / scale.y, a.z / scale.z}));
  }
  // One face per octant; (X, Y, Z) is counter-clockwise from outside when sx * sy * sz > 0.
  for (int sx : {1, -1})
    for (int sy : {1, -1})
      for (int sz : {1, -1}) {
        std::uint32_t x = sx > 0 ? 0 : 1, y = sy > 0 ? 2 : 3, z = sz > 0 ? 4 : 5;
        if (sx * sy * sz > 0)
          m.triangles.push_back({x, y, z});
        else
          m.triangles.push_back({x, z, y});
      }
  return m;
}

// A latitude-longitude sphere of radius r: hundreds of vertices, normals and colours.
Mesh uvSphere(int rings, int segments, float r) {
  Mesh m;
  const double pi = std::acos(-1.0);
  m.positions.push_back({0, 0, r});
  for (int i = 1; i < rings; ++i) {
    double theta = pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      double phi = 2 * pi * j / segments;
      m.positions.push_back({float(r * std::sin(theta) * std::cos(phi)),
                             float(r * std::sin(theta) * std::sin(phi)), float(r * std::cos(theta))});
    }
  }
  m.positions.push_back({0, 0, -r});
  for (const Vec3f& p : m.positions) {
    m.normals.push_back(normalized(p));
    m.colors.push_back({0.5f + 0.5f * p.x / r, 0.5f + 0.5f * p.y / r, 0.5f + 0.5f * p.z / r});
  }
  auto ringVertex = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * segments + (j % segments)); };
  const std::uint32_t south = std::uint32_t(m.positions.size() - 1);
  for (int j = 0; j < segments; ++j) m.triangles.push_back({0, ringVertex(1, j), ringVertex(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      std::uint32_t a = ringVertex(i, j), b = ringVertex(i + 1, j), c = ringVertex(i + 1, j + 1),
                    d = ringVertex(i, j + 1);
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  for (int j = 0; j < segments; ++j)
    m.triangles.push_back({south, ringVertex(rings - 1, j + 1), ringVertex(rings - 1, j)});
  return m;
}

Mesh withoutAttributes(Mesh m) {
  m.normals.clear();
  m.colors.clear();
  return m;
}

// Floats that a careless printer loses: a non-terminating binary fraction, the largest and
// smallest normal floats, a subnormal, negative zero, a repeating fraction, large integers.
Mesh awkwardTriangle() {
  Mesh m;
  m.positions = {{0.1f, -0.0f, 1e-30f},
                 {std::numeric_limits<float>::max(), 1e-40f, -123456.789f},
                 {std::numeric_limits<float>::min(), 7.0f / 3.0f, -1e10f}};
  m.triangles = {{0, 1, 2}};
  return m;
}

struct NamedMesh {
  const char* name;
  Mesh mesh;
};
std::vector<NamedMesh> fixtures() {
  return {{"tetrahedron", tetrahedron()},
          {"octahedron", octahedron()},
          {"sphere", uvSphere(12, 20, 1.5f)},
          {"bare tetrahedron", withoutAttributes(tetrahedron())},
          {"bare octahedron", withoutAttributes(octahedron())}};
}

// ---- Comparisons -----------------------------------------------------------------------------

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

void expectBitEqual(const Vec3f& got, const Vec3f& want, const std::string& what) {
  EXPECT_EQ(bits(got.x), bits(want.x)) << what << ".x " << got.x << " vs " << want.x;
  EXPECT_EQ(bits(got.y), bits(want.y)) << what << ".y " << got.y << " vs " << want.y;
  EXPECT_EQ(bits(got.z), bits(want.z)) << what << ".z " << got.z << " vs " << want.z;
}

void expectBitEqual(const std::vector<Vec3f>& got, const std::vector<Vec3f>& want,
                    const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) expectBitEqual(got[i], want[i], what + "[" + std::to_string(i) + "]");
}

float clamp01(float c) { return std::clamp(c, 0.0f, 1.0f); }
Vec3f clamp01(const Vec3f& c) { return {clamp01(c.x), clamp01(c.y), clamp01(c.z)}; }

// IEC 61966-2-1 in both directions, written here independently of the exporter.
double srgbFromLinear(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}
double linearFromSrgb(double s) { return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4); }

// The triangles read back must be the same, in the same order and with the same winding (a
// rotation of a triangle's corners keeps the winding, but the exporter has no reason to rotate).
void expectSameTriangles(const std::vector<Triangle>& got, const std::vector<Triangle>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t t = 0; t < got.size(); ++t) EXPECT_EQ(got[t], want[t]) << "triangle " << t;
}

// Read-back geometry is still closed, consistently oriented and outward (positive volume).
void expectSameSolid(const Mesh& got, const Mesh& want) {
  auto a = blot::polygonize::analyzeTopology(got), b = blot::polygonize::analyzeTopology(want);
  EXPECT_EQ(a.watertight(), b.watertight());
  EXPECT_EQ(a.consistentlyOriented(), b.consistentlyOriented());
  double va = blot::polygonize::enclosedVolume(got), vb = blot::polygonize::enclosedVolume(want);
  EXPECT_NEAR(va, vb, 1e-9 * std::max(1.0, std::abs(vb)));
}

std::vector<Triangle> trianglesFromFlat(const std::vector<std::uint32_t>& idx) {
  EXPECT_EQ(idx.size() % 3, 0u);
  std::vector<Triangle> out;
  for (std::size_t i = 0; i + 2 < idx.size(); i += 3) out.push_back({idx[i], idx[i + 1], idx[i + 2]});
  return out;
}


}  // namespace

// ---- Format names ----------------------------------------------------------------------------

TEST(MeshFormat, FromExtensionIgnoringCase) {
  EXPECT_EQ(meshFormatFromPath("a.obj"), MeshFormat::Obj);
  EXPECT_EQ(meshFormatFromPath("out/A.OBJ"), MeshFormat::Obj);
  EXPECT_EQ(meshFormatFromPath("/tmp/x.y/mesh.Ply"), MeshFormat::Ply);
  EXPECT_EQ(meshFormatFromPath("m.stl"), MeshFormat::Stl);
  EXPECT_EQ(meshFormatFromPath("m.sTl"), MeshFormat::Stl);
  EXPECT_EQ(meshFormatFromPath("model.GLB"), MeshFormat::Glb);
  EXPECT_EQ(meshFormatFromPath("model.gltf"), std::nullopt);  // JSON + .bin is not written
  EXPECT_EQ(meshFormatFromPath("mesh"), std::nullopt);
  EXPECT_EQ(meshFormatFromPath("mesh.obj.bak"), std::nullopt);
  EXPECT_EQ(meshFormatFromPath("dir.obj/mesh"), std::nullopt);
  EXPECT_EQ(meshFormatFromPath("mesh."), std::nullopt);
  EXPECT_EQ(meshFormatFromPath(""), std::nullopt);
  for (MeshFormat f : kAllFormats)
    EXPECT_EQ(meshFormatFromPath(std::string("x.") + blot::polygonize::meshFormatExtension(f)), f);
}

TEST(ExportFixtures, AreClosedAndOutward) {
  for (const auto& [name, m] : fixtures()) {
    SCOPED_TRACE(name);
    auto r = blot::polygonize::analyzeTopology(m);
    EXPECT_TRUE(r.watertight());
    EXPECT_TRUE(r.consistentlyOriented());
    EXPECT_EQ(r.degenerateTriangles, 0u);
    EXPECT_EQ(r.genus(), 0);
    EXPECT_GT(blot::polygonize::enclosedVolume(m), 0);
  }
  // The tetrahedron's volume is a third of the cube [-1, 1]^3.
  EXPECT_NEAR(blot::polygonize::enclosedVolume(tetrahedron()), 8.0 / 3.0, 1e-12);
}

// ---- OBJ -------------------------------------------------------------------------------------

TEST(ExportObj, RoundTrip) {
  for (const auto& [name, m] : fixtures()) {
    SCOPED_TRACE(name);
    std::string text = encodeMesh(m, MeshFormat::Obj);
    auto d = blot::test::readObj(text);
    ASSERT_FALSE(d.comments.empty());
    EXPECT_NE(d.comments[0].find("Blot"), std::string::npos);
    EXPECT_NE(d.comments[0].find(std::to_string(m.vertexCount()) + " vertices"), std::string::npos);
    EXPECT_NE(d.comments[0].find(std::to_string(m.triangleCount()) + " triangles"), std::string::npos);
    // Round-trip digits: the floats read back are the floats written.
    expectBitEqual(d.positions, m.positions, "position");
    expectBitEqual(d.normals, m.normals, "normal");
    EXPECT_EQ(d.facesHaveNormals, !m.normals.empty());
    // Colours are sRGB in [0, 1]; the float sRGB value is within float rounding of the exact one.
    ASSERT_EQ(d.colors.size(), m.colors.size());
    for (std::size_t i = 0; i < m.colors.size(); ++i) {
      const Vec3f &got = d.colors[i], &lin = m.colors[i];
      EXPECT_NEAR(got.x, srgbFromLinear(lin.x), 1e-6) << i;
      EXPECT_NEAR(got.y, srgbFromLinear(lin.y), 1e-6) << i;
      EXPECT_NEAR(got.z, srgbFromLinear(lin.z), 1e-6) << i;
      EXPECT_NEAR(linearFromSrgb(got.x), clamp01(lin.x), 1e-6) << i;
    }
    expectSameTriangles(d.triangles, m.triangles);
    Mesh back;
    back.positions = d.positions;
    back.triangles = d.triangles;
    expectSameSolid(back, m);
  }
}

TEST(ExportObj, LineShapes) {
  std::string text = encodeMesh(tetrahedron(), MeshFormat::Obj);
  EXPECT_EQ(text.rfind("# ", 0), 0u);
  EXPECT_NE(text.find("\nv 1 1 1 0 1 "), std::string::npos);  // colours follow the position
  EXPECT_NE(text.find("\nf 1//1 2//2 3//3\n"), std::string::npos);
  EXPECT_NE(text.find("\nvn "), std::string::npos);
  std::string bare = encodeMesh(withoutAttributes(tetrahedron()), MeshFormat::Obj);
  EXPECT_NE(bare.find("\nv 1 1 1\n"), std::string::npos);
  EXPECT_NE(bare.find("\nf 1 2 3\n"), std::string::npos);
  EXPECT_EQ(bare.find("vn"), std::string::npos);
  EXPECT_EQ(bare.find("//"), std::string::npos);
}

TEST(ExportObj, AwkwardFloatsRoundTripExactly) {
  Mesh m = awkwardTriangle();
  auto d = blot::test::readObj(encodeMesh(m, MeshFormat::Obj));
  expectBitEqual(d.positions, m.positions, "position");
  expectSameTriangles(d.triangles, m.triangles);
}

// ---- PLY -------------------------------------------------------------------------------------

TEST(ExportPly, RoundTrip) {
  for (const auto& [name, m] : fixtures()) {
    SCOPED_TRACE(name);
    auto d = blot::test::readPly(encodeMesh(m, MeshFormat::Ply));
    EXPECT_EQ(d.format, "binary_little_endian");
    ASSERT_EQ(d.elements.size(), 2u);
    EXPECT_EQ(d.elements[0].name, "vertex");
    EXPECT_EQ(d.elements[0].count, m.vertexCount());
    EXPECT_EQ(d.elements[1].name, "face");
    EXPECT_EQ(d.elements[1].count, m.triangleCount());

    std::vector<std::string> want = {"x", "y", "z"};
    if (!m.normals.empty()) want.insert(want.end(), {"nx", "ny", "nz"});
    if (!m.colors.empty()) want.insert(want.end(), {"red", "green", "blue"});
    EXPECT_EQ(d.propertyNames("vertex"), want);
    for (const auto& p : d.elements[0].properties)
      EXPECT_EQ(p.type, p.name == "red" || p.name == "green" || p.name == "blue" ? "uchar" : "float");
    ASSERT_EQ(d.elements[1].properties.size(), 1u);
    const auto& faceProp = d.elements[1].properties[0];
    EXPECT_TRUE(faceProp.list);
    EXPECT_EQ(faceProp.countType, "uchar");
    EXPECT_EQ(faceProp.type, "uint");
    EXPECT_EQ(faceProp.name, "vertex_indices");

    auto& v = d.scalars["vertex"];
    auto column = [&](const char* a, const char* b, const char* c) {
      std::vector<Vec3f> out;
      for (std::size_t i = 0; i < v[a].size(); ++i) out.push_back({float(v[a][i]), float(v[b][i]), float(v[c][i])});
      return out;
    };
    expectBitEqual(column("x", "y", "z"), m.positions, "position");
    if (!m.normals.empty()) expectBitEqual(column("nx", "ny", "nz"), m.normals, "normal");
    if (!m.colors.empty()) {
      for (std::size_t i = 0; i < m.colors.size(); ++i) {
        const float lin[3] = {m.colors[i].x, m.colors[i].y, m.colors[i].z};
        const double got[3] = {v["red"][i], v["green"][i], v["blue"][i]};
        for (int k = 0; k < 3; ++k) {
          // The byte is the rounded sRGB value, and decodes to the linear value within the
          // quantisation step (one byte in sRGB).
          EXPECT_LE(std::abs(got[k] / 255 - srgbFromLinear(lin[k])), 0.5 / 255 + 1e-9) << i << "," << k;
          EXPECT_NEAR(srgbFromLinear(linearFromSrgb(got[k] / 255)), srgbFromLinear(lin[k]), 1.0 / 255);
        }
      }
    }
    std::vector<Triangle> tris;
    for (const auto& f : d.lists["face"]["vertex_indices"]) {
      ASSERT_EQ(f.size(), 3u);
      tris.push_back({f[0], f[1], f[2]});
    }
    expectSameTriangles(tris, m.triangles);
  }
}

TEST(ExportPly, SrgbBytes) {
  Mesh m;
  m.positions.resize(4);
  m.colors = {{0.0f, 1.0f, 0.5f}, {0.0031308f, 0.2140f, 0.05f}, {-0.5f, 2.0f, 0.18f}, {1e-4f, 0.999f, 0.73f}};
  auto d = blot::test::readPly(encodeMesh(m, MeshFormat::Ply));
  auto& v = d.scalars["vertex"];
  std::vector<double> red = v["red"], green = v["green"], blue = v["blue"];
  // Reference bytes: round(255 * srgb(c)), computed by hand from IEC 61966-2-1.
  EXPECT_EQ(red, (std::vector<double>{0, 10, 0, 0}));        // 0, 12.92 * 0.0031308 * 255 = 10.3, clamp, 0.33
  EXPECT_EQ(green, (std::vector<double>{255, 127, 255, 255}));  // 1, 127.49, clamp, 254.89
  EXPECT_EQ(blue, (std::vector<double>{188, 63, 118, 222}));    // 187.52, 63.19, 117.65, 221.94
}

TEST(ExportPly, DataFollowsHeaderExactly) {
  Mesh m = tetrahedron();
  std::string bytes = encodeMesh(m, MeshFormat::Ply);
  std::size_t end = bytes.find("end_header\n") + 11;
  // 4 vertices of 3 + 3 floats and 3 bytes, 4 faces of a byte and 3 uints.
  EXPECT_EQ(bytes.size() - end, 4u * 27 + 4u * 13);
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
}

// ---- STL -------------------------------------------------------------------------------------

TEST(ExportStl, RoundTrip) {
  for (const auto& [name, m] : fixtures()) {
    SCOPED_TRACE(name);
    std::string bytes = encodeMesh(m, MeshFormat::Stl);
    EXPECT_EQ(bytes.size(), 84 + 50 * m.triangleCount());
    auto d = blot::test::readStl(bytes);
    EXPECT_NE(d.header.rfind("solid", 0), 0u) << "a binary STL must not start like an ASCII one";
    ASSERT_EQ(d.facets.size(), m.triangleCount());
    Mesh back;
    for (std::size_t t = 0; t < d.facets.size(); ++t) {
      const auto& f = d.facets[t];
      const auto& tri = m.triangles[t];
      for (int k = 0; k < 3; ++k) {
        expectBitEqual(f.v[std::size_t(k)], m.positions[tri[std::size_t(k)]], "facet vertex");
        back.positions.push_back(f.v[std::size_t(k)]);
      }
      back.triangles.push_back({std::uint32_t(3 * t), std::uint32_t(3 * t + 1), std::uint32_t(3 * t + 2)});
      EXPECT_EQ(f.attribute, 0);
      // The facet normal is the unit geometric normal, pointing to the side the winding says.
      const Vec3f &a = f.v[0], &b = f.v[1], &c = f.v[2];
      double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z, vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
      double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
      double len = std::sqrt(nx * nx + ny * ny + nz * nz);
      EXPECT_NEAR(f.normal.x, nx / len, 1e-6);
      EXPECT_NEAR(f.normal.y, ny / len, 1e-6);
      EXPECT_NEAR(f.normal.z, nz / len, 1e-6);
      EXPECT_NEAR(std::hypot(f.normal.x, f.normal.y, f.normal.z), 1.0, 1e-6);
    }
    // Unwelded, the facets enclose the same volume with the same orientation.
    EXPECT_NEAR(blot::polygonize::enclosedVolume(back), blot::polygonize::enclosedVolume(m), 1e-9);
  }
}

TEST(ExportStl, OutwardFacetNormalsOfAConvexSolid) {
  Mesh m = octahedron();
  auto d = blot::test::readStl(encodeMesh(m, MeshFormat::Stl));
  const Vec3f center{0.1f, -0.25f, 3.0f};
  for (const auto& f : d.facets) {
    double cx = (f.v[0].x + f.v[1].x + f.v[2].x) / 3 - center.x;
    double cy = (f.v[0].y + f.v[1].y + f.v[2].y) / 3 - center.y;
    double cz = (f.v[0].z + f.v[1].z + f.v[2].z) / 3 - center.z;
    EXPECT_GT(f.normal.x * cx + f.normal.y * cy + f.normal.z * cz, 0);
  }
}

TEST(ExportStl, DegenerateTriangleHasZeroNormal) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  m.triangles = {{0, 1, 2}, {0, 0, 1}};
  auto d = blot::test::readStl(encodeMesh(m, MeshFormat::Stl));
  ASSERT_EQ(d.facets.size(), 2u);
  for (const auto& f : d.facets) expectBitEqual(f.normal, Vec3f{0, 0, 0}, "normal");
}

TEST(ExportStl, AwkwardFloatsAreCopied) {
  Mesh m = awkwardTriangle();
  auto d = blot::test::readStl(encodeMesh(m, MeshFormat::Stl));
  ASSERT_EQ(d.facets.size(), 1u);
  for (int k = 0; k < 3; ++k) expectBitEqual(d.facets[0].v[std::size_t(k)], m.positions[std::size_t(k)], "v");
  const Vec3f& n = d.facets[0].normal;
  EXPECT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
}

// ---- GLB -------------------------------------------------------------------------------------

namespace {

std::size_t num(const json::Value& v) { return std::size_t(v.number); }

// The structural rules of a GLB file that do not depend on its content.
// A file with a mesh has one scene with one node; an empty one has an empty scene only.
void expectGlbContainerRules(const blot::test::GlbData& d, std::size_t fileSize, bool hasMesh = true) {
  EXPECT_EQ(d.version, 2u);
  EXPECT_EQ(d.length, fileSize);
  EXPECT_EQ(d.jsonChunkLength % 4, 0u);
  EXPECT_EQ(fileSize % 4, 0u);
  // JSON padding is spaces (JSON whitespace) after the closing brace.
  std::size_t last = d.jsonText.find_last_not_of(" \n");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(d.jsonText[last], '}');
  if (d.binChunkLength) {
    EXPECT_EQ(*d.binChunkLength % 4, 0u);
  }
  const json::Value* asset = d.json.find("asset");
  ASSERT_TRUE(asset);
  ASSERT_TRUE(asset->find("version"));
  EXPECT_EQ(asset->find("version")->string, "2.0");
  ASSERT_TRUE(asset->find("generator"));
  EXPECT_EQ(asset->find("generator")->string, "Blot");
  // One scene, the default scene, with one node.
  ASSERT_TRUE(d.json.find("scene"));
  EXPECT_EQ(d.json.find("scene")->number, 0);
  ASSERT_TRUE(d.json.find("scenes"));
  ASSERT_EQ(d.json.find("scenes")->array.size(), 1u);
  const json::Value* nodes = d.json.find("scenes")->array[0].find("nodes");
  if (!hasMesh) {
    EXPECT_FALSE(nodes);
    EXPECT_FALSE(d.json.find("nodes"));
    return;
  }
  ASSERT_TRUE(nodes);
  ASSERT_EQ(nodes->array.size(), 1u);
  EXPECT_EQ(nodes->array[0].number, 0);
  ASSERT_TRUE(d.json.find("nodes"));
  ASSERT_EQ(d.json.find("nodes")->array.size(), 1u);
}

}  // namespace

TEST(ExportGlb, RoundTrip) {
  for (const auto& [name, m] : fixtures()) {
    SCOPED_TRACE(name);
    std::string bytes = encodeMesh(m, MeshFormat::Glb);
    auto d = blot::test::readGlb(bytes);
    expectGlbContainerRules(d, bytes.size());
    ASSERT_TRUE(d.binChunkLength);
    const json::Value& node = d.json.find("nodes")->array[0];
    ASSERT_TRUE(node.find("mesh"));
    EXPECT_EQ(node.find("mesh")->number, 0);

    ASSERT_TRUE(d.json.find("meshes"));
    ASSERT_EQ(d.json.find("meshes")->array.size(), 1u);
    const json::Value* prims = d.json.find("meshes")->array[0].find("primitives");
    ASSERT_TRUE(prims);
    ASSERT_EQ(prims->array.size(), 1u);
    const json::Value& prim = prims->array[0];
    ASSERT_TRUE(prim.find("mode"));
    EXPECT_EQ(prim.find("mode")->number, 4);
    const json::Value& attrs = *prim.find("attributes");
    std::size_t expectAttrs = 1 + (m.normals.empty() ? 0 : 1) + (m.colors.empty() ? 0 : 1);
    EXPECT_EQ(attrs.object.size(), expectAttrs);

    // POSITION, with min and max equal to the component-wise bounds of the data.
    ASSERT_TRUE(attrs.find("POSITION"));
    std::size_t posIndex = num(*attrs.find("POSITION"));
    expectBitEqual(d.vec3Accessor(posIndex), m.positions, "POSITION");
    const json::Value& posAcc = d.item("accessors", posIndex);
    ASSERT_TRUE(posAcc.find("min") && posAcc.find("max"));
    ASSERT_EQ(posAcc.find("min")->array.size(), 3u);
    ASSERT_EQ(posAcc.find("max")->array.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      float lo = std::numeric_limits<float>::infinity(), hi = -lo;
      for (const Vec3f& p : m.positions) {
        float c = k == 0 ? p.x : k == 1 ? p.y : p.z;
        lo = std::min(lo, c);
        hi = std::max(hi, c);
      }
      // The JSON number is the float itself (as a double), not a rounded neighbour.
      EXPECT_EQ(posAcc.find("min")->array[std::size_t(k)].number, double(lo)) << k;
      EXPECT_EQ(posAcc.find("max")->array[std::size_t(k)].number, double(hi)) << k;
    }
    if (!m.normals.empty()) {
      ASSERT_TRUE(attrs.find("NORMAL"));
      expectBitEqual(d.vec3Accessor(num(*attrs.find("NORMAL"))), m.normals, "NORMAL");
    }
    if (!m.colors.empty()) {
      ASSERT_TRUE(attrs.find("COLOR_0"));
      std::vector<Vec3f> want;
      for (const Vec3f& c : m.colors) want.push_back(clamp01(c));  // linear, as glTF specifies
      expectBitEqual(d.vec3Accessor(num(*attrs.find("COLOR_0"))), want, "COLOR_0");
    }
    ASSERT_TRUE(prim.find("indices"));
    std::size_t idxIndex = num(*prim.find("indices"));
    auto tris = trianglesFromFlat(d.uintAccessor(idxIndex));
    expectSameTriangles(tris, m.triangles);

    // Buffer views: vertex data to ARRAY_BUFFER, indices to ELEMENT_ARRAY_BUFFER, 4-aligned,
    // packed back to back to the buffer's end.
    const auto& accessors = d.json.find("accessors")->array;
    const auto& views = d.json.find("bufferViews")->array;
    EXPECT_EQ(accessors.size(), expectAttrs + 1);
    EXPECT_EQ(views.size(), expectAttrs + 1);
    std::size_t total = 0;
    for (std::size_t i = 0; i < accessors.size(); ++i) {
      const json::Value& view = views[num(*accessors[i].find("bufferView"))];
      EXPECT_EQ(d.uint(view, "byteOffset", 0) % 4, 0u);
      EXPECT_EQ(d.uint(view, "target"), i == idxIndex ? 34963u : 34962u);
      EXPECT_FALSE(view.find("byteStride"));
      total += d.uint(view, "byteLength");
    }
    ASSERT_EQ(d.json.find("buffers")->array.size(), 1u);
    EXPECT_EQ(d.uint(d.json.find("buffers")->array[0], "byteLength"), total);
    EXPECT_EQ(total, m.vertexCount() * 12 * expectAttrs + m.triangleCount() * 12);

    Mesh back;
    back.positions = d.vec3Accessor(posIndex);
    back.triangles = tris;
    expectSameSolid(back, m);
  }
}

TEST(ExportGlb, AwkwardFloatsMinMax) {
  Mesh m = awkwardTriangle();
  std::string bytes = encodeMesh(m, MeshFormat::Glb);
  auto d = blot::test::readGlb(bytes);
  expectGlbContainerRules(d, bytes.size());
  expectBitEqual(d.vec3Accessor(0), m.positions, "POSITION");
  const json::Value& acc = d.item("accessors", 0);
  const auto &mn = acc.find("min")->array, &mx = acc.find("max")->array;
  EXPECT_EQ(float(mn[0].number), std::numeric_limits<float>::min());
  EXPECT_EQ(float(mx[0].number), std::numeric_limits<float>::max());
  EXPECT_EQ(float(mn[1].number), 0.0f);  // -0 and 1e-40: the minimum is (negative) zero
  EXPECT_EQ(float(mx[1].number), 7.0f / 3.0f);
  EXPECT_EQ(float(mn[2].number), -1e10f);
  EXPECT_EQ(float(mx[2].number), 1e-30f);
}

TEST(ExportGlb, OddSizedBufferStillAligned) {
  // One triangle without attributes: 36 bytes of positions, 12 of indices; the JSON's length
  // depends on the numbers, so its padding varies.
  for (float x : {1.0f, 0.5f, 0.123f, 123456.7f}) {
    Mesh m;
    m.positions = {{0, 0, 0}, {x, 0, 0}, {0, x, 0}};
    m.triangles = {{0, 1, 2}};
    std::string bytes = encodeMesh(m, MeshFormat::Glb);
    auto d = blot::test::readGlb(bytes);
    expectGlbContainerRules(d, bytes.size());
    EXPECT_EQ(d.binChunkLength, 48u);
  }
}

// ---- Empty meshes and invalid input ----------------------------------------------------------

// A mesh with an origin (as the mesher makes far from the world's origin): OBJ and PLY carry
// the world positions origin + offset in double, glTF the offsets and the origin as the
// node's translation, STL the world positions rounded to float.
TEST(ExportOrigin, WorldPositionsInEveryFormat) {
  Mesh m = tetrahedron();
  for (Vec3f& p : m.positions) p = {p.x * 0.01f, p.y * 0.01f + 0.3f, p.z * 0.01f};
  m.origin = {1e6 + 0.3, -2e6, 5e5 + 0.123};
  auto world = [&](std::size_t i) { return m.origin + blot::blobtree::Vec3{m.positions[i].x, m.positions[i].y, m.positions[i].z}; };

  const std::string obj = encodeMesh(m, MeshFormat::Obj);
  std::istringstream lines(obj);
  std::size_t v = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream in(line.substr(2));
    double x, y, z;
    in >> x >> y >> z;
    ASSERT_LT(v, m.positions.size());
    EXPECT_EQ(x, world(v).x) << line;
    EXPECT_EQ(y, world(v).y) << line;
    EXPECT_EQ(z, world(v).z) << line;
    ++v;
  }
  EXPECT_EQ(v, m.positions.size());

  auto ply = blot::test::readPly(encodeMesh(m, MeshFormat::Ply));
  ASSERT_EQ(ply.propertyNames("vertex")[0], "x");
  EXPECT_EQ(ply.element("vertex")->properties[0].type, "double");
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    EXPECT_EQ(ply.scalars["vertex"]["x"][i], world(i).x);
    EXPECT_EQ(ply.scalars["vertex"]["y"][i], world(i).y);
    EXPECT_EQ(ply.scalars["vertex"]["z"][i], world(i).z);
  }

  const std::string glb = encodeMesh(m, MeshFormat::Glb);
  auto d = blot::test::readGlb(glb);
  expectGlbContainerRules(d, glb.size());
  const json::Value* t = d.json.find("nodes")->array[0].find("translation");
  ASSERT_TRUE(t);
  ASSERT_EQ(t->array.size(), 3u);
  EXPECT_EQ(t->array[0].number, m.origin.x);
  EXPECT_EQ(t->array[1].number, m.origin.y);
  EXPECT_EQ(t->array[2].number, m.origin.z);
  expectBitEqual(d.vec3Accessor(0), m.positions, "POSITION");

  auto stl = blot::test::readStl(encodeMesh(m, MeshFormat::Stl));
  ASSERT_EQ(stl.facets.size(), m.triangles.size());
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto w = world(m.triangles[f][k]);
      EXPECT_EQ(stl.facets[f].v[k], (Vec3f{float(w.x), float(w.y), float(w.z)}));
    }

  m.origin.y = std::numeric_limits<double>::quiet_NaN();
  for (MeshFormat f : kAllFormats) EXPECT_THROW(encodeMesh(m, f), Error);
}

TEST(ExportEmpty, EveryFormatIsValid) {
  Mesh m;
  auto obj = blot::test::readObj(encodeMesh(m, MeshFormat::Obj));
  EXPECT_TRUE(obj.positions.empty());
  EXPECT_TRUE(obj.triangles.empty());

  auto ply = blot::test::readPly(encodeMesh(m, MeshFormat::Ply));
  ASSERT_EQ(ply.elements.size(), 2u);
  EXPECT_EQ(ply.elements[0].count, 0u);
  EXPECT_EQ(ply.elements[1].count, 0u);

  std::string stl = encodeMesh(m, MeshFormat::Stl);
  EXPECT_EQ(stl.size(), 84u);
  EXPECT_TRUE(blot::test::readStl(stl).facets.empty());

  // glTF has no empty accessors: an empty default scene, and no buffer at all.
  std::string glb = encodeMesh(m, MeshFormat::Glb);
  auto d = blot::test::readGlb(glb);
  expectGlbContainerRules(d, glb.size(), false);
  EXPECT_FALSE(d.binChunkLength);
  EXPECT_EQ(glb.size(), 20 + d.jsonChunkLength);
  for (const char* key : {"nodes", "meshes", "accessors", "bufferViews", "buffers"})
    EXPECT_FALSE(d.json.find(key)) << key;
}

TEST(ExportEmpty, VerticesWithoutTrianglesInGlbAreDropped) {
  Mesh m = tetrahedron();
  m.triangles.clear();
  std::string glb = encodeMesh(m, MeshFormat::Glb);
  auto d = blot::test::readGlb(glb);
  expectGlbContainerRules(d, glb.size(), false);
  EXPECT_FALSE(d.json.find("meshes"));
  EXPECT_FALSE(d.binChunkLength);
  // The other formats keep the vertices.
  EXPECT_EQ(blot::test::readObj(encodeMesh(m, MeshFormat::Obj)).positions.size(), 4u);
  EXPECT_EQ(blot::test::readPly(encodeMesh(m, MeshFormat::Ply)).elements[0].count, 4u);
}

TEST(ExportInvalid, BrokenMeshesAreRefused) {
  Mesh outOfRange = tetrahedron();
  outOfRange.triangles.push_back({0, 1, 4});
  Mesh fewNormals = tetrahedron();
  fewNormals.normals.pop_back();
  Mesh fewColors = tetrahedron();
  fewColors.colors.pop_back();
  Mesh nanPosition = tetrahedron();
  nanPosition.positions[2].y = std::numeric_limits<float>::quiet_NaN();
  Mesh infNormal = tetrahedron();
  infNormal.normals[1].z = std::numeric_limits<float>::infinity();
  struct Case {
    const char* name;
    Mesh mesh;
    const char* keyword;
  };
  for (const auto& [name, mesh, keyword] :
       {Case{"index", outOfRange, "vertex 4"}, Case{"normals", fewNormals, "normals"},
        Case{"colours", fewColors, "colours"}, Case{"nan", nanPosition, "non-finite position"},
        Case{"inf", infNormal, "non-finite normal"}})
    for (MeshFormat f : kAllFormats) {
      SCOPED_TRACE(std::string(name) + " " + blot::polygonize::meshFormatExtension(f));
      try {
        encodeMesh(mesh, f);
        ADD_FAILURE() << "no error";
      } catch (const Error& e) {
        EXPECT_NE(e.message().find(keyword), std::string::npos) << e.what();
      }
    }
}

TEST(ExportNormals, NonUnitNormalsAreRepaired) {
  Mesh m = tetrahedron();
  const Mesh original = m;
  m.normals[0] = {2 * m.normals[0].x, 2 * m.normals[0].y, 2 * m.normals[0].z};  // too long
  m.normals[1] = {0, 0, 0};  // a vanishing gradient
  m.normals[2] = {1e-30f * m.normals[2].x, 1e-30f * m.normals[2].y, 1e-30f * m.normals[2].z};  // tiny
  for (MeshFormat f : {MeshFormat::Obj, MeshFormat::Ply, MeshFormat::Glb}) {
    SCOPED_TRACE(blot::polygonize::meshFormatExtension(f));
    std::string bytes = encodeMesh(m, f);
    std::vector<Vec3f> normals;
    if (f == MeshFormat::Obj) {
      normals = blot::test::readObj(bytes).normals;
    } else if (f == MeshFormat::Ply) {
      auto d = blot::test::readPly(bytes);
      auto& v = d.scalars["vertex"];
      for (std::size_t i = 0; i < v["nx"].size(); ++i)
        normals.push_back({float(v["nx"][i]), float(v["ny"][i]), float(v["nz"][i])});
    } else {
      auto d = blot::test::readGlb(bytes);
      normals = d.vec3Accessor(num(*d.item("meshes", 0).find("primitives")->array[0].find("attributes")->find("NORMAL")));
    }
    ASSERT_EQ(normals.size(), 4u);
    for (const Vec3f& n : normals) EXPECT_NEAR(std::hypot(n.x, n.y, n.z), 1.0, 1e-6);
    // Rescaled normals keep their direction; the zero one takes the direction of the vertex's
    // triangles, which for a regular tetrahedron is the direction of the vertex itself.
    for (std::size_t i : {0u, 1u, 2u}) {
      const Vec3f &got = normals[i], &want = original.normals[i];
      EXPECT_NEAR(got.x * want.x + got.y * want.y + got.z * want.z, 1.0, 1e-6) << i;
    }
    expectBitEqual(normals[3], original.normals[3], "untouched unit normal");
  }
}

// ---- writeMesh -------------------------------------------------------------------------------

TEST(WriteMesh, FileEqualsEncodedBytes) {
  TempDir dir;
  Mesh m = octahedron();
  for (MeshFormat f : kAllFormats) {
    std::string ext = blot::polygonize::meshFormatExtension(f);
    for (std::string name : {"mesh." + ext, "UPPER." + [&] {
                               std::string u = ext;
                               for (char& c : u) c = char(std::toupper(static_cast<unsigned char>(c)));
                               return u;
                             }()}) {
      SCOPED_TRACE(name);
      writeMesh(m, dir / name);
      EXPECT_EQ(readFile(dir / name), encodeMesh(m, f));
    }
  }
  // Nothing but the outputs: no temporary files left behind.
  EXPECT_EQ(listDir(dir.path()).size(), 8u);
}

TEST(WriteMesh, ReplacesAnExistingFile) {
  TempDir dir;
  std::string path = dir / "m.stl";
  writeMesh(octahedron(), path);
  writeMesh(tetrahedron(), path);
  EXPECT_EQ(readFile(path), encodeMesh(tetrahedron(), MeshFormat::Stl));
  EXPECT_EQ(listDir(dir.path()), std::vector<std::string>{"m.stl"});
}

TEST(WriteMesh, UnknownExtensionThrowsAndWritesNothing) {
  TempDir dir;
  for (const char* name : {"mesh.xyz", "mesh", "mesh.gltf", "mesh.obj.tmp"}) {
    SCOPED_TRACE(name);
    std::string path = dir / name;
    try {
      writeMesh(tetrahedron(), path);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      for (const char* ext : {".obj", ".ply", ".stl", ".glb"})
        EXPECT_NE(e.message().find(ext), std::string::npos) << e.what();
      EXPECT_EQ(e.location().file, path);
    }
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_TRUE(listDir(dir.path()).empty());
}

TEST(WriteMesh, MissingFolderThrows) {
  TempDir dir;
  std::string path = dir / "no/such/folder/mesh.obj";
  EXPECT_THROW(writeMesh(tetrahedron(), path), Error);
  try {
    writeMesh(tetrahedron(), path);
  } catch (const Error& e) {
    EXPECT_EQ(e.location().file, path);
  }
  EXPECT_FALSE(fs::exists(dir / "no"));
  EXPECT_TRUE(listDir(dir.path()).empty());
}

TEST(WriteMesh, BrokenMeshWritesNothingAndNamesThePath) {
  TempDir dir;
  std::string path = dir / "m.glb";
  Mesh m = tetrahedron();
  m.triangles.push_back({0, 1, 9});
  try {
    writeMesh(m, path);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.location().file, path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  EXPECT_TRUE(listDir(dir.path()).empty());
}
