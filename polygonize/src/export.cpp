#include "blot/polygonize/export.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string_view>

#include <tbb/parallel_pipeline.h>

#include "blot/blobtree/error.h"
#include "blot/blobtree/json.h"
#include "blot/blobtree/byte_sink.h"
#include "blot/blobtree/output.h"
#include "blot/blobtree/scene.h"

namespace blot::polygonize {

namespace {

using blobtree::ByteSink;

// ---- Checks and conversions shared by the encoders ------------------------------------------

bool finite(const Vec3f& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The mesh invariants every encoder relies on; a broken mesh must not become a broken file.
void checkMesh(const Mesh& mesh) {
  const std::size_t n = mesh.positions.size();
  if (!(std::isfinite(mesh.origin.x) && std::isfinite(mesh.origin.y) && std::isfinite(mesh.origin.z)))
    throw Error("cannot export the mesh: its origin is not finite");
  if (!mesh.normals.empty() && mesh.normals.size() != n)
    throw Error("cannot export the mesh: " + std::to_string(mesh.normals.size()) + " normals for " +
                std::to_string(n) + " vertices (need none or one per vertex)");
  if (!mesh.colors.empty() && mesh.colors.size() != n)
    throw Error("cannot export the mesh: " + std::to_string(mesh.colors.size()) + " colours for " +
                std::to_string(n) + " vertices (need none or one per vertex)");
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw Error("cannot export the mesh: more than 2^32 vertices");
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(mesh.positions[i]))
      throw Error("cannot export the mesh: vertex " + std::to_string(i) + " has a non-finite position");
    if (!mesh.normals.empty() && !finite(mesh.normals[i]))
      throw Error("cannot export the mesh: vertex " + std::to_string(i) + " has a non-finite normal");
    if (!mesh.colors.empty() && !finite(mesh.colors[i]))
      throw Error("cannot export the mesh: vertex " + std::to_string(i) + " has a non-finite colour");
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      if (v >= n)
        throw Error("cannot export the mesh: triangle " + std::to_string(t) + " uses vertex " +
                    std::to_string(v) + " of " + std::to_string(n));
}

// Normals are unit by the Mesh contract, and glTF validators reject ones that are not. A
// normal whose length is off by more than float rounding is renormalised; a zero one (a
// vanishing field gradient) becomes the area-weighted normal of the triangles around its
// vertex, or +z for a vertex no triangle uses. Unit normals are kept bit for bit.
bool unitLength(const Vec3f& n) {
  double l2 = double(n.x) * n.x + double(n.y) * n.y + double(n.z) * n.z;
  return std::abs(l2 - 1) <= 2e-5;
}

Vec3f normalizedOr(double x, double y, double z, Vec3f fallback) {
  double len = std::sqrt(x * x + y * y + z * z);
  if (!(len > 0) || !std::isfinite(len)) return fallback;
  return {float(x / len), float(y / len), float(z / len)};
}

Mesh withUnitNormals(const Mesh& mesh) {
  Mesh m = mesh;
  std::vector<std::array<double, 3>> faceSum;  // filled on the first zero normal
  for (std::size_t i = 0; i < m.normals.size(); ++i) {
    Vec3f& n = m.normals[i];
    if (unitLength(n)) continue;
    constexpr Vec3f kUnset{0, 0, 0};
    n = normalizedOr(n.x, n.y, n.z, kUnset);
    if (!(n == kUnset)) continue;
    if (faceSum.empty()) {
      // Twice the area times the unit normal of each triangle, summed at its corners.
      faceSum.assign(m.positions.size(), {0, 0, 0});
      for (const auto& t : m.triangles) {
        const Vec3f &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
        double ux = double(b.x) - a.x, uy = double(b.y) - a.y, uz = double(b.z) - a.z;
        double vx = double(c.x) - a.x, vy = double(c.y) - a.y, vz = double(c.z) - a.z;
        std::array<double, 3> cross{uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
        for (std::uint32_t v : t)
          for (int k = 0; k < 3; ++k) faceSum[v][std::size_t(k)] += cross[std::size_t(k)];
      }
    }
    n = normalizedOr(faceSum[i][0], faceSum[i][1], faceSum[i][2], Vec3f{0, 0, 1});
  }
  return m;
}

float clamp01(float c) { return std::clamp(c, 0.0f, 1.0f); }

// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
float linearToSrgb(float linear) {
  double c = clamp01(linear);
  double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
  return float(std::clamp(s, 0.0, 1.0));
}


// The sRGB value of a linear colour channel, memoised: a mesh's colours come from a few
// primitives' colours blended, so most channels repeat and std::pow runs once per distinct
// value. A direct-mapped table keyed by the float's bits; a miss computes and replaces. The
// results are those of linearToSrgb bit for bit.
class SrgbCache {
 public:
  SrgbCache() { keys_.fill(kEmpty); }
  float srgb(float linear) {
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(linear);
    const std::size_t slot = ((bits * 2654435761u) >> 20) & (kSlots - 1);
    if (keys_[slot] != bits) {
      keys_[slot] = bits;
      values_[slot] = linearToSrgb(linear);
    }
    return values_[slot];
  }
  // The 8-bit sRGB value, rounded to nearest.
  std::uint8_t srgb8(float linear) { return std::uint8_t(std::lround(double(srgb(linear)) * 255.0)); }

 private:
  static constexpr std::size_t kSlots = 4096;
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;  // a NaN: colours are finite (checkMesh)
  std::array<std::uint32_t, kSlots> keys_;
  std::array<float, kSlots> values_{};
};

// ---- Output buffers -------------------------------------------------------------------------
// The encoders write through room(n)/advance(k), put and append, either straight into the
// output's ByteSink or, for blocks encoded in parallel, into a Chunk: a growable buffer that
// keeps its capacity from one block to the next.
class Chunk {
 public:
  char* room(std::size_t n) {
    if (cap_ - len_ < n) grow(n);
    return data_.get() + len_;
  }
  void advance(std::size_t k) { len_ += k; }
  void put(char c) {
    *room(1) = c;
    ++len_;
  }
  void append(const void* p, std::size_t n) {
    std::memcpy(room(n), p, n);
    len_ += n;
  }
  void append(std::string_view s) { append(s.data(), s.size()); }
  void clear() { len_ = 0; }
  std::string_view view() const { return {data_.get(), len_}; }

 private:
  void grow(std::size_t n) {
    const std::size_t cap = std::max({cap_ * 2, len_ + n, std::size_t(1) << 16});
    auto data = std::make_unique_for_overwrite<char[]>(cap);
    if (len_) std::memcpy(data.get(), data_.get(), len_);
    data_ = std::move(data);
    cap_ = cap;
  }
  std::unique_ptr<char[]> data_;
  std::size_t cap_ = 0, len_ = 0;
};

// Encodes items [0, count) in blocks of `block` items: `encode(begin, end, chunk)` writes a
// block's bytes into `chunk`, blocks are encoded on TBB's threads, and their bytes reach `out`
// in order. A few blocks are in flight at a time (each of a few hundred kB), so the file never
// sits whole in memory; the chunk buffers are reused round-robin (the last stage runs blocks
// in order, so block i + kTokens only starts once block i has been written).
template <class Encode>
void encodeBlocks(ByteSink& out, std::size_t count, std::size_t block, const Encode& encode) {
  constexpr std::size_t kTokens = 8;
  if (count == 0) return;
  std::array<Chunk, kTokens> chunks;
  std::size_t next = 0;
  tbb::parallel_pipeline(
      kTokens,
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> std::size_t {
                                            if (next * block >= count) {
                                              fc.stop();
                                              return 0;
                                            }
                                            return next++;
                                          }) &
          tbb::make_filter<std::size_t, std::size_t>(tbb::filter_mode::parallel,
                                                     [&](std::size_t b) {
                                                       Chunk& c = chunks[b % kTokens];
                                                       c.clear();
                                                       encode(b * block, std::min(count, (b + 1) * block), c);
                                                       return b;
                                                     }) &
          tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order,
                                              [&](std::size_t b) { out.append(chunks[b % kTokens].view()); }));
}

// Little-endian binary output, independent of the host's byte order.
template <class T>
T byteswap(T v) {
  T r = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) r = T((r << 8) | ((v >> (8 * i)) & 0xFF));
  return r;
}

// Little-endian integers: the bytes as they are on a little-endian host (one append instead
// of a push_back per byte: the encoders write hundreds of megabytes at high resolutions).
template <class T, class Out>
void putLE(Out& out, T v) {
  if constexpr (std::endian::native != std::endian::little) v = byteswap(v);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  out.append(bytes, sizeof(T));
}
template <class Out>
void putU8(Out& out, std::uint8_t v) { out.put(char(v)); }
template <class Out>
void putU16(Out& out, std::uint16_t v) { putLE(out, v); }
template <class Out>
void putU32(Out& out, std::uint32_t v) { putLE(out, v); }
template <class Out>
void putF64(Out& out, double v) { putLE(out, std::bit_cast<std::uint64_t>(v)); }

// A vertex's world position: the mesh's origin plus its float offset, in double.
blobtree::Vec3 worldPosition(const Mesh& mesh, const Vec3f& p) {
  return {mesh.origin.x + double(p.x), mesh.origin.y + double(p.y), mesh.origin.z + double(p.z)};
}
Vec3f worldPositionF(const Mesh& mesh, const Vec3f& p) {
  if (mesh.origin == blobtree::Vec3{}) return p;
  const blobtree::Vec3 w = worldPosition(mesh, p);
  return {float(w.x), float(w.y), float(w.z)};
}

template <class Out>
void putVec3(Out& out, const Vec3f& v) {
  if constexpr (std::endian::native == std::endian::little) {
    static_assert(sizeof(Vec3f) == 12);
    out.append(&v, 12);
  } else {
    for (float c : {v.x, v.y, v.z}) putU32(out, std::bit_cast<std::uint32_t>(c));
  }
}

// The shortest decimal text that reads back as exactly `v` (at most 9 significant digits, like
// %.9g, but locale-independent and without trailing noise: 0.1f prints as "0.1"), formatted
// in place in the output's buffer.
template <class Out, class T>
void putText(Out& out, T v) {
  constexpr std::size_t kMax = 32;  // the longest double ("-2.2250738585072014e-308") fits
  char* p = out.room(kMax);
  out.advance(std::size_t(std::to_chars(p, p + kMax, v).ptr - p));
}

// ---- Wavefront OBJ --------------------------------------------------------------------------
// Layout (Wavefront "Object Files (.obj)", Advanced Visualizer manual, Appendix B1):
//   # comment lines
//   v x y z [r g b]     one per vertex; the colour triple is the de-facto extension read by
//                       MeshLab, Blender and Open3D, in sRGB [0, 1]; world positions, printed
//                       as the shortest decimal of the float (or, for a mesh with an
//                       origin, of the double origin + offset)
//   vn nx ny nz         one per vertex when the mesh has normals
//   f a//a b//b c//c    1-based indices, counter-clockwise seen from outside ("f a b c"
//                       without normals)
// Number formatting is most of the work: the lines are formatted in parallel blocks.
constexpr std::size_t kTextBlock = 8192;  // lines per block (about 0.5 MB of text)

void encodeObj(const Mesh& mesh, ByteSink& out) {
  out.append("# Blot mesh: ");
  putText(out, std::uint64_t(mesh.positions.size()));
  out.append(" vertices, ");
  putText(out, std::uint64_t(mesh.triangles.size()));
  out.append(" triangles\n");
  const bool colors = !mesh.colors.empty();
  if (colors) out.append("# vertex colours: v x y z r g b, sRGB in [0, 1]\n");
  // Vertices: each coordinate as its float, or as the double origin + offset where the origin
  // has one; colours in sRGB.
  encodeBlocks(out, mesh.positions.size(), kTextBlock, [&](std::size_t begin, std::size_t end, Chunk& c) {
    SrgbCache srgb;
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3f& p = mesh.positions[i];
      c.append("v ", 2);
      const float f[3] = {p.x, p.y, p.z};
      for (int a = 0; a < 3; ++a) {
        if (a) c.put(' ');
        if (mesh.origin[a] == 0) putText(c, f[a]);
        else putText(c, mesh.origin[a] + double(f[a]));
      }
      if (colors) {
        const Vec3f& col = mesh.colors[i];
        for (float channel : {col.x, col.y, col.z}) {
          c.put(' ');
          putText(c, srgb.srgb(channel));
        }
      }
      c.put('\n');
    }
  });
  // Normals.
  encodeBlocks(out, mesh.normals.size(), kTextBlock, [&](std::size_t begin, std::size_t end, Chunk& c) {
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3f& n = mesh.normals[i];
      c.append("vn ", 3);
      putText(c, n.x);
      c.put(' ');
      putText(c, n.y);
      c.put(' ');
      putText(c, n.z);
      c.put('\n');
    }
  });
  // Faces, 1-based.
  const bool normals = !mesh.normals.empty();
  encodeBlocks(out, mesh.triangles.size(), kTextBlock, [&](std::size_t begin, std::size_t end, Chunk& c) {
    for (std::size_t t = begin; t < end; ++t) {
      c.put('f');
      for (std::uint32_t v : mesh.triangles[t]) {
        c.put(' ');
        putText(c, std::uint64_t(v) + 1);
        if (normals) {
          c.append("//", 2);
          putText(c, std::uint64_t(v) + 1);
        }
      }
      c.put('\n');
    }
  });
}

// ---- PLY ------------------------------------------------------------------------------------
// Layout (Greg Turk, "The PLY Polygon File Format", 1994; binary as written by the Stanford
// 3D Scanning Repository tools): an ASCII header ending in "end_header\n", then for each
// vertex its properties in header order, then for each face a uchar count (3) and three uint
// indices, all little-endian:
//   ply / format binary_little_endian 1.0 / comment ...
//   element vertex N: float x y z [float nx ny nz] [uchar red green blue]   (colours sRGB;
//                     x y z are double for a mesh with an origin: its world positions)
//   element face M: property list uchar uint vertex_indices
void encodePly(const Mesh& mesh, ByteSink& out) {
  const bool normals = !mesh.normals.empty(), colors = !mesh.colors.empty();
  const bool wide = !(mesh.origin == blobtree::Vec3{});
  out.append("ply\nformat binary_little_endian 1.0\ncomment Blot mesh\nelement vertex ");
  putText(out, std::uint64_t(mesh.positions.size()));
  out.append(wide ? "\nproperty double x\nproperty double y\nproperty double z\n"
                  : "\nproperty float x\nproperty float y\nproperty float z\n");
  if (normals) out.append("property float nx\nproperty float ny\nproperty float nz\n");
  if (colors) out.append("property uchar red\nproperty uchar green\nproperty uchar blue\n");
  out.append("element face ");
  putText(out, std::uint64_t(mesh.triangles.size()));
  out.append("\nproperty list uchar uint vertex_indices\nend_header\n");

  // Vertices: position, normal, colour, interleaved.
  SrgbCache srgb;
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    if (wide) {
      const blobtree::Vec3 w = worldPosition(mesh, mesh.positions[i]);
      putF64(out, w.x), putF64(out, w.y), putF64(out, w.z);
    } else {
      putVec3(out, mesh.positions[i]);
    }
    if (normals) putVec3(out, mesh.normals[i]);
    if (colors) {
      const Vec3f& c = mesh.colors[i];
      putU8(out, srgb.srgb8(c.x));
      putU8(out, srgb.srgb8(c.y));
      putU8(out, srgb.srgb8(c.z));
    }
  }
  // Faces: the count 3, then the indices; a record is 13 bytes.
  for (const auto& t : mesh.triangles) {
    char rec[13];
    rec[0] = 3;
    for (int k = 0; k < 3; ++k) {
      std::uint32_t v = t[std::size_t(k)];
      if constexpr (std::endian::native != std::endian::little) v = byteswap(v);
      std::memcpy(rec + 1 + 4 * k, &v, 4);
    }
    out.append(rec, sizeof rec);
  }
}

// ---- STL ------------------------------------------------------------------------------------
// Layout (3D Systems, "StereoLithography Interface Specification", 1989, binary form), all
// little-endian:
//   80-byte header (must not begin with "solid", which marks the ASCII form)
//   uint32 triangle count
//   per triangle: float normal[3], float v1[3], v2[3], v3[3] (counter-clockwise seen from
//   outside, the normal pointing outwards), uint16 attribute byte count (0)
// STL has only float world positions: far from the origin they are as coarse as float is.
Vec3f facetNormal(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  double ux = double(b.x) - a.x, uy = double(b.y) - a.y, uz = double(b.z) - a.z;
  double vx = double(c.x) - a.x, vy = double(c.y) - a.y, vz = double(c.z) - a.z;
  double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (!(len > 0) || !std::isfinite(len)) return {};  // degenerate: the zero normal
  return {float(nx / len), float(ny / len), float(nz / len)};
}

void checkStl(const Mesh& mesh) {
  if (mesh.triangles.size() > std::numeric_limits<std::uint32_t>::max())
    throw Error("cannot export the mesh as STL: more than 2^32 triangles");
}

void encodeStl(const Mesh& mesh, ByteSink& out) {
  char header[80] = "Blot binary STL";  // the rest zeros
  out.append(header, sizeof header);
  putU32(out, std::uint32_t(mesh.triangles.size()));
  // The facets, straight into the sink (a facet is a few dozen cycles of work: formatting in
  // parallel blocks would cost more in copies and hand-overs than it saves).
  for (const auto& t : mesh.triangles) {
    const Vec3f& a = mesh.positions[t[0]];
    const Vec3f& b = mesh.positions[t[1]];
    const Vec3f& c = mesh.positions[t[2]];
    putVec3(out, facetNormal(a, b, c));
    putVec3(out, worldPositionF(mesh, a));
    putVec3(out, worldPositionF(mesh, b));
    putVec3(out, worldPositionF(mesh, c));
    putU16(out, 0);
  }
}

// ---- glTF 2.0 binary (GLB) ------------------------------------------------------------------
// Layout (Khronos, "glTF 2.0 Specification", section 4.4 "Binary glTF Layout"), little-endian:
//   header: uint32 magic "glTF", uint32 version 2, uint32 total length
//   chunk 0: uint32 length, uint32 type "JSON", UTF-8 JSON padded with spaces to 4 bytes
//   chunk 1: uint32 length, uint32 type "BIN\0", the buffer padded with zeros to 4 bytes
// The BIN chunk holds, tightly packed and each 4-byte aligned: positions (VEC3 float),
// normals (VEC3 float), colours (VEC3 float, linear, section 3.7.2.1 "COLOR_n") and indices
// (SCALAR uint32). One bufferView per attribute (target 34962 ARRAY_BUFFER, 34963
// ELEMENT_ARRAY_BUFFER for the indices), one accessor per bufferView, one primitive (mode 4,
// triangles, counter-clockwise front faces as glTF requires), one mesh, one node, one scene.
// A mesh with an origin keeps its float offsets and puts the origin in the node's
// translation (section 5.25 "Node"), which glTF readers compose in double or better.
// Every part's size is known from the counts, so the JSON is made first and the BIN chunk
// streamed after it.
constexpr std::uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;     // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;      // "BIN\0"
constexpr int kFloat = 5126, kUnsignedInt = 5125;    // accessor componentType
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kTriangles = 4;

json::Value number(double v) { return json::Value::makeNumber(v); }

json::Value vec3Array(const Vec3f& v) {
  json::Value a = json::Value::makeArray();
  a.push(number(v.x));
  a.push(number(v.y));
  a.push(number(v.z));
  return a;
}

// The GLB's JSON chunk (padded) and the BIN chunk's size, for streaming the rest.
struct GlbLayout {
  std::string json;     // padded with spaces to a multiple of 4
  std::size_t bin = 0;  // BIN chunk bytes (a multiple of 4: every part is), 0 for none
  std::size_t total = 0;
};

GlbLayout layoutGlb(const Mesh& mesh) {
  using json::Value;
  Value doc = Value::makeObject();
  Value asset = Value::makeObject();
  asset.set("version", Value::makeString("2.0"));
  asset.set("generator", Value::makeString("Blot"));
  doc.set("asset", std::move(asset));
  // Without triangles there is nothing to draw and glTF allows no empty accessor, so the file
  // is just the default scene, empty (the validator reports no issue for it; an empty node
  // would draw an info message, an empty "nodes" array an error).
  const bool hasMesh = !mesh.triangles.empty();
  doc.set("scene", number(0));
  Value scene = Value::makeObject();
  if (hasMesh) scene.set("nodes", Value::makeArray()).push(number(0));
  doc.set("scenes", Value::makeArray()).push(std::move(scene));

  std::size_t bin = 0;
  if (hasMesh) {
    Value views = Value::makeArray(), accessors = Value::makeArray();
    Value attributes = Value::makeObject();
    // Appends one tightly packed bufferView of `bytes` bytes and returns its index.
    auto addView = [&](std::size_t bytes, int target) {
      Value view = Value::makeObject();
      view.set("buffer", number(0));
      view.set("byteOffset", number(double(bin)));
      view.set("byteLength", number(double(bytes)));
      view.set("target", number(target));
      views.push(std::move(view));
      bin += bytes;
      return double(views.array.size() - 1);
    };
    auto addVec3 = [&](const char* semantic, const std::vector<Vec3f>& data, bool bounds) {
      Value accessor = Value::makeObject();
      accessor.set("bufferView", number(addView(data.size() * 12, kArrayBuffer)));
      accessor.set("componentType", number(kFloat));
      accessor.set("count", number(double(data.size())));
      accessor.set("type", Value::makeString("VEC3"));
      if (bounds) {  // required for POSITION (glTF 2.0 section 3.7.2.1)
        Vec3f lo = data[0], hi = data[0];
        for (const Vec3f& v : data) {
          lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
          hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
        }
        accessor.set("min", vec3Array(lo));
        accessor.set("max", vec3Array(hi));
      }
      accessors.push(std::move(accessor));
      attributes.set(semantic, number(double(accessors.array.size() - 1)));
    };
    addVec3("POSITION", mesh.positions, true);
    if (!mesh.normals.empty()) addVec3("NORMAL", mesh.normals, false);
    if (!mesh.colors.empty()) addVec3("COLOR_0", mesh.colors, false);

    Value indices = Value::makeObject();
    indices.set("bufferView", number(addView(mesh.triangles.size() * 12, kElementArrayBuffer)));
    indices.set("componentType", number(kUnsignedInt));
    indices.set("count", number(double(mesh.triangles.size() * 3)));
    indices.set("type", Value::makeString("SCALAR"));
    accessors.push(std::move(indices));

    Value primitive = Value::makeObject();
    primitive.set("attributes", std::move(attributes));
    primitive.set("indices", number(double(accessors.array.size() - 1)));
    primitive.set("mode", number(kTriangles));
    Value gltfMesh = Value::makeObject();
    gltfMesh.set("name", Value::makeString("blot"));
    gltfMesh.set("primitives", Value::makeArray()).push(std::move(primitive));
    Value node = Value::makeObject();
    node.set("name", Value::makeString("blot"));
    node.set("mesh", number(0));
    if (!(mesh.origin == blobtree::Vec3{})) {
      json::Value t = json::Value::makeArray();
      for (double c : {mesh.origin.x, mesh.origin.y, mesh.origin.z}) t.push(number(c));
      node.set("translation", std::move(t));
    }
    doc.set("nodes", Value::makeArray()).push(std::move(node));

    doc.set("meshes", Value::makeArray()).push(std::move(gltfMesh));
    doc.set("accessors", std::move(accessors));
    doc.set("bufferViews", std::move(views));
    Value buffer = Value::makeObject();
    buffer.set("byteLength", number(double(bin)));
    doc.set("buffers", Value::makeArray()).push(std::move(buffer));
  }

  // Chunks: JSON padded with spaces, BIN with zeros (its parts are multiples of 4 already).
  GlbLayout g;
  g.json = json::write(doc);
  g.json.resize((g.json.size() + 3) & ~std::size_t(3), ' ');
  g.bin = bin;
  g.total = 12 + 8 + g.json.size() + (bin == 0 ? 0 : 8 + bin);
  if (g.total > std::numeric_limits<std::uint32_t>::max())
    throw Error("cannot export the mesh as GLB: the file would exceed 4 GiB");
  return g;
}

void encodeGlb(const Mesh& mesh, const GlbLayout& g, ByteSink& out) {
  // Header and the JSON chunk.
  putU32(out, kGlbMagic);
  putU32(out, 2);
  putU32(out, std::uint32_t(g.total));
  putU32(out, std::uint32_t(g.json.size()));
  putU32(out, kChunkJson);
  out.append(g.json);
  if (g.bin == 0) return;
  // The BIN chunk: positions, normals, colours (clamped to [0, 1]), indices.
  putU32(out, std::uint32_t(g.bin));
  putU32(out, kChunkBin);
  for (const Vec3f& v : mesh.positions) putVec3(out, v);
  for (const Vec3f& v : mesh.normals) putVec3(out, v);
  for (const Vec3f& v : mesh.colors) putVec3(out, Vec3f{clamp01(v.x), clamp01(v.y), clamp01(v.z)});
  for (const auto& t : mesh.triangles)
    for (std::uint32_t v : t) putU32(out, v);
}

// A mesh checked and ready to encode: its normals repaired where needed (a copy only then),
// and what a format must know before its first byte (the GLB's JSON and sizes). Everything
// that can reject a mesh happens here, before an output file is touched.
struct Prepared {
  Mesh repaired;
  const Mesh* mesh = nullptr;
  GlbLayout glb;
};

void prepare(const Mesh& mesh, MeshFormat format, Prepared& p) {
  checkMesh(mesh);
  p.mesh = &mesh;
  if (!std::all_of(mesh.normals.begin(), mesh.normals.end(), unitLength)) {
    p.repaired = withUnitNormals(mesh);
    p.mesh = &p.repaired;
  }
  if (format == MeshFormat::Stl) checkStl(*p.mesh);
  if (format == MeshFormat::Glb) p.glb = layoutGlb(*p.mesh);
}

void encode(const Prepared& p, MeshFormat format, ByteSink& out) {
  switch (format) {
    case MeshFormat::Obj: return encodeObj(*p.mesh, out);
    case MeshFormat::Ply: return encodePly(*p.mesh, out);
    case MeshFormat::Stl: return encodeStl(*p.mesh, out);
    case MeshFormat::Glb: return encodeGlb(*p.mesh, p.glb, out);
  }
  throw Error("unknown mesh format");
}

}  // namespace

std::optional<MeshFormat> meshFormatFromPath(const std::string& path) {
  // The extension is what follows the last dot of the last path component.
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return std::nullopt;
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "obj") return MeshFormat::Obj;
  if (ext == "ply") return MeshFormat::Ply;
  if (ext == "stl") return MeshFormat::Stl;
  if (ext == "glb") return MeshFormat::Glb;
  return std::nullopt;
}

const char* meshFormatExtension(MeshFormat format) {
  switch (format) {
    case MeshFormat::Obj: return "obj";
    case MeshFormat::Ply: return "ply";
    case MeshFormat::Stl: return "stl";
    case MeshFormat::Glb: return "glb";
  }
  return "";
}

std::string encodeMesh(const Mesh& mesh, MeshFormat format) {
  Prepared p;
  prepare(mesh, format, p);
  blobtree::StringSink sink;
  // The string's size up front (exact for the binary formats, an estimate for OBJ): growing it
  // by doubling would copy and page-fault the file's bytes several times over.
  const Mesh& m = *p.mesh;
  const std::size_t n = m.positions.size(), t = m.triangles.size();
  switch (format) {
    case MeshFormat::Obj: sink.reserve(128 + n * 80 + t * 40); break;
    case MeshFormat::Ply: sink.reserve(512 + n * 39 + t * 13); break;
    case MeshFormat::Stl: sink.reserve(84 + t * 50); break;
    case MeshFormat::Glb: sink.reserve(p.glb.total); break;
  }
  encode(p, format, sink);
  return sink.take();
}

void writeMesh(const Mesh& mesh, const std::string& path) {
  std::optional<MeshFormat> format = meshFormatFromPath(path);
  if (!format)
    throw Error("unknown mesh file extension; use .obj, .ply, .stl or .glb", FileLoc{path});
  Prepared p;
  try {
    prepare(mesh, *format, p);
  } catch (const Error& e) {
    throw Error(e.message(), FileLoc{path});  // say which output failed
  }
  // Streamed to the file in chunks; errors of the write itself name the path already.
  blobtree::writeFileAtomicStreamed(path, [&](blobtree::ByteSink& sink) { encode(p, *format, sink); });
}

}  // namespace blot::polygonize
