// Small, strict readers for the mesh files Blot writes (OBJ, binary PLY, binary STL, GLB), so
// that tests can read an export back and compare it with the mesh it came from. They are
// written independently of polygonize/src/export.cpp from the format specifications, check
// the structural rules of each format as they go, and throw std::runtime_error with a message
// on anything malformed. Header-only test helper.
#pragma once

#include <array>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "blot/blobtree/json.h"
#include "blot/polygonize/mesh.h"

namespace blot::test {

using polygonize::Vec3f;
using Triangle = std::array<std::uint32_t, 3>;

[[noreturn]] inline void readFail(const std::string& what) { throw std::runtime_error(what); }

// ---- Little-endian byte access with bounds checks --------------------------------------------

class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes, std::size_t pos = 0) : b_(bytes), pos_(pos) {}
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return b_.size() - pos_; }
  void need(std::size_t n) const {
    if (left() < n) readFail("truncated: need " + std::to_string(n) + " bytes at " + std::to_string(pos_));
  }
  std::uint8_t u8() {
    need(1);
    return std::uint8_t(b_[pos_++]);
  }
  std::uint16_t u16() {
    std::uint16_t lo = u8(), hi = u8();
    return std::uint16_t(lo | (hi << 8));
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int shift = 0; shift < 32; shift += 8) v |= std::uint32_t(u8()) << shift;
    return v;
  }
  float f32() { return std::bit_cast<float>(u32()); }
  double f64() {
    std::uint64_t lo = u32(), hi = u32();
    return std::bit_cast<double>(lo | (hi << 32));
  }
  Vec3f vec3() {
    float x = f32(), y = f32(), z = f32();
    return {x, y, z};
  }
  std::string_view take(std::size_t n) {
    need(n);
    auto s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  std::string_view b_;
  std::size_t pos_;
};

// ---- Wavefront OBJ ---------------------------------------------------------------------------

struct ObjData {
  std::vector<Vec3f> positions, colors, normals;  // colours as written (sRGB [0, 1])
  std::vector<Triangle> triangles;                 // 0-based
  bool facesHaveNormals = false;                   // every corner is "a//a"
  std::vector<std::string> comments;
};

inline float parseFloat(std::string_view s) {
  float v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) readFail("bad number '" + std::string(s) + "'");
  return v;
}

inline std::uint32_t parseIndex(std::string_view s) {
  std::uint64_t v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v == 0 || v > 0xFFFFFFFFull)
    readFail("bad index '" + std::string(s) + "'");
  return std::uint32_t(v - 1);
}

inline std::vector<std::string_view> splitSpaces(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

inline ObjData readObj(std::string_view text) {
  ObjData d;
  std::size_t faces = 0, facesWithNormals = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) readFail("OBJ: last line is not terminated");
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    if (line.empty()) continue;
    if (line[0] == '#') {
      d.comments.emplace_back(line.substr(1));
      continue;
    }
    auto tok = splitSpaces(line);
    if (tok[0] == "v") {
      if (tok.size() != 4 && tok.size() != 7) readFail("OBJ: v needs 3 or 6 numbers: " + std::string(line));
      d.positions.push_back({parseFloat(tok[1]), parseFloat(tok[2]), parseFloat(tok[3])});
      if (tok.size() == 7) d.colors.push_back({parseFloat(tok[4]), parseFloat(tok[5]), parseFloat(tok[6])});
    } else if (tok[0] == "vn") {
      if (tok.size() != 4) readFail("OBJ: vn needs 3 numbers");
      d.normals.push_back({parseFloat(tok[1]), parseFloat(tok[2]), parseFloat(tok[3])});
    } else if (tok[0] == "f") {
      if (tok.size() != 4) readFail("OBJ: only triangles expected: " + std::string(line));
      Triangle t{};
      bool withNormals = true;
      for (int k = 0; k < 3; ++k) {
        std::string_view corner = tok[std::size_t(k) + 1];
        std::size_t slash = corner.find("//");
        if (slash == std::string_view::npos) {
          if (corner.find('/') != std::string_view::npos) readFail("OBJ: unexpected texture index");
          withNormals = false;
          t[std::size_t(k)] = parseIndex(corner);
        } else {
          std::uint32_t v = parseIndex(corner.substr(0, slash));
          std::uint32_t n = parseIndex(corner.substr(slash + 2));
          if (v != n) readFail("OBJ: normal index differs from vertex index");
          t[std::size_t(k)] = v;
        }
      }
      ++faces;
      if (withNormals) ++facesWithNormals;
      d.triangles.push_back(t);
    } else {
      readFail("OBJ: unexpected statement: " + std::string(line));
    }
  }
  if (!d.colors.empty() && d.colors.size() != d.positions.size()) readFail("OBJ: colours on some vertices only");
  if (facesWithNormals != 0 && facesWithNormals != faces) readFail("OBJ: normals on some faces only");
  d.facesHaveNormals = faces > 0 && facesWithNormals == faces;
  for (const auto& t : d.triangles)
    for (auto v : t) {
      if (v >= d.positions.size()) readFail("OBJ: face index out of range");
      if (d.facesHaveNormals && v >= d.normals.size()) readFail("OBJ: normal index out of range");
    }
  return d;
}

// ---- PLY (binary_little_endian 1.0) ----------------------------------------------------------

struct PlyProperty {
  std::string name, type;
  bool list = false;
  std::string countType;  // list only
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};
struct PlyData {
  std::string format;
  std::vector<std::string> comments;
  std::vector<PlyElement> elements;
  // Per element, per property: the values of scalar properties in file order (as double, so
  // float and integer values are exact) and the lists of list properties.
  std::map<std::string, std::map<std::string, std::vector<double>>> scalars;
  std::map<std::string, std::map<std::string, std::vector<std::vector<std::uint32_t>>>> lists;

  const PlyElement* element(const std::string& name) const {
    for (const auto& e : elements)
      if (e.name == name) return &e;
    return nullptr;
  }
  std::vector<std::string> propertyNames(const std::string& elementName) const {
    std::vector<std::string> out;
    if (const PlyElement* e = element(elementName))
      for (const auto& p : e->properties) out.push_back(p.name);
    return out;
  }
};

inline double plyRead(ByteReader& r, const std::string& type) {
  if (type == "char" || type == "int8") return double(std::int8_t(r.u8()));
  if (type == "uchar" || type == "uint8") return r.u8();
  if (type == "short" || type == "int16") return double(std::int16_t(r.u16()));
  if (type == "ushort" || type == "uint16") return r.u16();
  if (type == "int" || type == "int32") return double(std::int32_t(r.u32()));
  if (type == "uint" || type == "uint32") return r.u32();
  if (type == "float" || type == "float32") return r.f32();
  if (type == "double" || type == "float64") return r.f64();
  readFail("PLY: unknown type " + type);
}

inline PlyData readPly(std::string_view bytes) {
  PlyData d;
  const std::string_view endHeader = "end_header\n";
  std::size_t headerEnd = bytes.find(endHeader);
  if (bytes.substr(0, 4) != "ply\n" || headerEnd == std::string_view::npos) readFail("PLY: no header");
  std::istringstream header(std::string(bytes.substr(0, headerEnd)));
  std::string line;
  std::getline(header, line);  // "ply"
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw == "format") {
      std::string version;
      ls >> d.format >> version;
      if (version != "1.0") readFail("PLY: version " + version);
    } else if (kw == "comment") {
      d.comments.push_back(line.substr(8));
    } else if (kw == "element") {
      PlyElement e;
      ls >> e.name >> e.count;
      if (!ls) readFail("PLY: bad element line");
      d.elements.push_back(e);
    } else if (kw == "property") {
      if (d.elements.empty()) readFail("PLY: property before element");
      PlyProperty p;
      std::string t;
      ls >> t;
      if (t == "list") {
        p.list = true;
        ls >> p.countType >> p.type >> p.name;
      } else {
        p.type = t;
        ls >> p.name;
      }
      if (!ls) readFail("PLY: bad property line");
      d.elements.back().properties.push_back(p);
    } else {
      readFail("PLY: unexpected header line: " + line);
    }
  }
  if (d.format != "binary_little_endian") readFail("PLY: format " + d.format);
  ByteReader r(bytes, headerEnd + endHeader.size());
  for (const auto& e : d.elements)
    for (std::size_t i = 0; i < e.count; ++i)
      for (const auto& p : e.properties) {
        if (p.list) {
          double n = plyRead(r, p.countType);
          std::vector<std::uint32_t> items;
          for (double k = 0; k < n; ++k) items.push_back(std::uint32_t(plyRead(r, p.type)));
          d.lists[e.name][p.name].push_back(std::move(items));
        } else {
          d.scalars[e.name][p.name].push_back(plyRead(r, p.type));
        }
      }
  if (r.left() != 0) readFail("PLY: " + std::to_string(r.left()) + " bytes after the data");
  return d;
}

// ---- STL (binary) ----------------------------------------------------------------------------

struct StlFacet {
  Vec3f normal;
  std::array<Vec3f, 3> v;
  std::uint16_t attribute = 0;
};
struct StlData {
  std::string header;  // 80 bytes
  std::vector<StlFacet> facets;
};

inline StlData readStl(std::string_view bytes) {
  StlData d;
  ByteReader r(bytes);
  d.header = std::string(r.take(80));
  std::uint32_t n = r.u32();
  if (r.left() != std::size_t(n) * 50)
    readFail("STL: " + std::to_string(n) + " facets but " + std::to_string(r.left()) + " bytes");
  for (std::uint32_t i = 0; i < n; ++i) {
    StlFacet f;
    f.normal = r.vec3();
    for (auto& v : f.v) v = r.vec3();
    f.attribute = r.u16();
    d.facets.push_back(f);
  }
  return d;
}

// ---- glTF 2.0 binary (GLB) -------------------------------------------------------------------

struct GlbData {
  std::uint32_t version = 0, length = 0;
  std::uint32_t jsonChunkLength = 0;
  std::optional<std::uint32_t> binChunkLength;
  std::string jsonText;  // with its padding
  std::string bin;       // with its padding
  json::Value json;

  const json::Value& at(const json::Value& v, std::string_view key) const {
    const json::Value* x = v.find(key);
    if (!x) readFail("GLB: missing key " + std::string(key));
    return *x;
  }
  std::size_t uint(const json::Value& v, std::string_view key, std::optional<std::size_t> dflt = {}) const {
    const json::Value* x = v.find(key);
    if (!x) {
      if (dflt) return *dflt;
      readFail("GLB: missing key " + std::string(key));
    }
    if (x->type != json::Type::Number || x->number < 0 || x->number != double(std::size_t(x->number)))
      readFail("GLB: " + std::string(key) + " is not a non-negative integer");
    return std::size_t(x->number);
  }
  const json::Value& item(std::string_view array, std::size_t i) const {
    const json::Value& a = at(json, array);
    if (a.type != json::Type::Array || i >= a.array.size())
      readFail("GLB: " + std::string(array) + "[" + std::to_string(i) + "] does not exist");
    return a.array[i];
  }

  // The bytes an accessor reads, after checking the glTF rules on offsets, alignment and
  // lengths (glTF 2.0 sections 3.6.2.4 "Data Alignment" and 3.6.2.2 "Buffer Views").
  std::string_view accessorBytes(std::size_t accessorIndex, int componentType, std::string_view type,
                                 std::size_t* countOut) const {
    const json::Value& acc = item("accessors", accessorIndex);
    if (int(uint(acc, "componentType")) != componentType) readFail("GLB: unexpected componentType");
    if (at(acc, "type").string != type) readFail("GLB: unexpected accessor type");
    const std::size_t components = type == "VEC3" ? 3 : 1, componentSize = 4;
    const std::size_t count = uint(acc, "count");
    if (count == 0) readFail("GLB: accessor count 0");
    const json::Value& view = item("bufferViews", uint(acc, "bufferView"));
    const json::Value& buffer = item("buffers", uint(view, "buffer"));
    const std::size_t bufferLength = uint(buffer, "byteLength");
    if (buffer.find("uri")) readFail("GLB: the buffer has a uri");
    if (!binChunkLength || bufferLength > *binChunkLength || *binChunkLength - bufferLength > 3)
      readFail("GLB: buffer byteLength does not match the BIN chunk");
    const std::size_t viewOffset = uint(view, "byteOffset", 0), viewLength = uint(view, "byteLength");
    const std::size_t accOffset = uint(acc, "byteOffset", 0);
    const std::size_t stride = uint(view, "byteStride", components * componentSize);
    if (accOffset % componentSize != 0 || (viewOffset + accOffset) % componentSize != 0)
      readFail("GLB: accessor not aligned to its component size");
    if (viewOffset + viewLength > bufferLength) readFail("GLB: bufferView exceeds the buffer");
    const std::size_t need = accOffset + stride * (count - 1) + components * componentSize;
    if (need > viewLength) readFail("GLB: accessor exceeds its bufferView");
    if (stride != components * componentSize) readFail("GLB: strided access not supported here");
    *countOut = count;
    return std::string_view(bin).substr(viewOffset + accOffset, count * components * componentSize);
  }
  std::vector<Vec3f> vec3Accessor(std::size_t i) const {
    std::size_t count = 0;
    ByteReader r(accessorBytes(i, 5126, "VEC3", &count));
    std::vector<Vec3f> out(count);
    for (auto& v : out) v = r.vec3();
    return out;
  }
  std::vector<std::uint32_t> uintAccessor(std::size_t i) const {
    std::size_t count = 0;
    ByteReader r(accessorBytes(i, 5125, "SCALAR", &count));
    std::vector<std::uint32_t> out(count);
    for (auto& v : out) v = r.u32();
    return out;
  }
};

inline GlbData readGlb(std::string_view bytes) {
  GlbData d;
  ByteReader r(bytes);
  if (r.take(4) != "glTF") readFail("GLB: bad magic");
  d.version = r.u32();
  d.length = r.u32();
  if (d.length != bytes.size()) readFail("GLB: header length differs from the file size");
  d.jsonChunkLength = r.u32();
  if (r.take(4) != "JSON") readFail("GLB: first chunk is not JSON");
  d.jsonText = std::string(r.take(d.jsonChunkLength));
  if (r.left() > 0) {
    d.binChunkLength = r.u32();
    if (r.take(4) != std::string_view("BIN\0", 4)) readFail("GLB: second chunk is not BIN");
    d.bin = std::string(r.take(*d.binChunkLength));
  }
  if (r.left() != 0) readFail("GLB: bytes after the chunks");
  d.json = json::parse(d.jsonText, "glb.json");
  return d;
}

}  // namespace blot::test
