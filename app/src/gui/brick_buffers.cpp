#include "brick_buffers.h"

#include <algorithm>

namespace blot::app::gui {

using polygonize::Mesh;
using polygonize::Mesher;
using polygonize::Vec3f;

MeshPieces MeshPieces::changedIn(const Mesher& mesher) {
  MeshPieces p;
  const Mesher::Changes& c = mesher.changes();
  p.all = c.all;
  p.origin = mesher.origin();
  for (const Mesher::BrickKey& k : c.all ? mesher.bricks() : c.changed)
    p.pieces[k] = std::make_shared<const Mesh>(mesher.piece(k));
  if (!c.all)
    for (const Mesher::BrickKey& k : c.removed) p.pieces.emplace(k, nullptr);
  return p;
}

MeshPieces MeshPieces::whole(const Mesh& mesh) {
  MeshPieces p;
  p.all = true;
  p.origin = mesh.origin;
  p.pieces[{0, 0, 0}] = std::make_shared<const Mesh>(mesh);
  return p;
}

void MeshPieces::merge(MeshPieces&& newer) {
  if (newer.all) {
    *this = std::move(newer);
    return;
  }
  for (auto& [k, m] : newer.pieces) pieces[k] = std::move(m);
}

namespace {

void normalise(std::vector<BrickBuffers::Range>& rs) {
  std::sort(rs.begin(), rs.end(), [](const auto& a, const auto& b) { return a.begin < b.begin; });
  std::vector<BrickBuffers::Range> out;
  for (const auto& r : rs) {
    if (!out.empty() && r.begin <= out.back().end) out.back().end = std::max(out.back().end, r.end);
    else out.push_back(r);
  }
  rs.swap(out);
}

}  // namespace

BrickBuffers::Slot BrickBuffers::allocate(std::size_t vertices, std::size_t indices) {
  Slot s;
  s.vCap = vertices + vertices / 4 + 4;
  s.iCap = indices + (indices / 12) * 3 + 12;  // a quarter more triangles, and four
  s.vBase = vertices_.size() / kFloatsPerVertex;
  s.iBase = indices_.size();
  vertices_.resize((s.vBase + s.vCap) * kFloatsPerVertex, 0.f);
  indices_.resize(s.iBase + s.iCap, 0);
  return s;
}

// Interleaves the piece into the slot's ranges; normals the piece lacks come from its
// triangles, colours it lacks are grey.
void BrickBuffers::write(Slot& s, const Mesh& piece) {
  const std::size_t n = piece.positions.size();
  std::vector<Vec3f> flat;
  const std::vector<Vec3f>* normals = &piece.normals;
  if (piece.normals.size() != n) {
    flat.assign(n, {});
    for (const auto& t : piece.triangles) {
      const auto &a = piece.positions[t[0]], &b = piece.positions[t[1]], &c = piece.positions[t[2]];
      float ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z, wx = c.x - a.x, wy = c.y - a.y, wz = c.z - a.z;
      Vec3f f{uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx};
      for (auto i : t) flat[i].x += f.x, flat[i].y += f.y, flat[i].z += f.z;
    }
    normals = &flat;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3f& p = piece.positions[i];
    const Vec3f& q = (*normals)[i];
    const Vec3f c = piece.colors.size() == n ? piece.colors[i] : Vec3f{0.8f, 0.8f, 0.8f};
    float* o = &vertices_[(s.vBase + i) * kFloatsPerVertex];
    o[0] = p.x, o[1] = p.y, o[2] = p.z, o[3] = q.x, o[4] = q.y, o[5] = q.z, o[6] = c.x, o[7] = c.y, o[8] = c.z;
  }
  std::uint32_t* ix = &indices_[s.iBase];
  std::size_t k = 0;
  for (const auto& t : piece.triangles)
    for (std::uint32_t v : t) ix[k++] = std::uint32_t(s.vBase + v);
  s.triangles = piece.triangles.size();
  triangles_ += s.triangles;
  if (!rebuilt_) {
    vertexRanges_.push_back({s.vBase * kFloatsPerVertex, (s.vBase + n) * kFloatsPerVertex});
    indexRanges_.push_back({s.iBase, s.iBase + k});
  }
}

void BrickBuffers::apply(const MeshPieces& p) {
  vertexRanges_.clear(), indexRanges_.clear();
  rebuilt_ = p.all;
  if (p.all) {
    slots_.clear(), vertices_.clear(), indices_.clear();
    triangles_ = 0;
    origin_ = p.origin;
  }
  for (const auto& [key, piece] : p.pieces) {
    auto it = slots_.find(key);
    // A piece gone, or outgrowing its ranges: the old ranges are not drawn any more, and not
    // reused until the layout is compacted.
    const bool gone = !piece || piece->triangles.empty();
    if (it != slots_.end() &&
        (gone || piece->positions.size() > it->second.vCap || 3 * piece->triangles.size() > it->second.iCap)) {
      triangles_ -= it->second.triangles;
      slots_.erase(it);
      it = slots_.end();
    }
    if (gone) continue;
    if (it == slots_.end()) it = slots_.emplace(key, allocate(piece->positions.size(), 3 * piece->triangles.size())).first;
    else triangles_ -= it->second.triangles;
    write(it->second, *piece);
  }
  // More room unused than used: lay the buffers out again, tightly.
  const std::size_t used = 3 * triangles_;
  if (!rebuilt_ && indices_.size() - used > used + 4096) compact();
  normalise(vertexRanges_), normalise(indexRanges_);
  // One draw per run of adjacent live ranges.
  drawFirst_.clear(), drawCount_.clear();
  std::vector<std::pair<std::size_t, std::size_t>> live;
  for (const auto& [key, s] : slots_) live.push_back({s.iBase, 3 * s.triangles});
  std::sort(live.begin(), live.end());
  for (const auto& [first, count] : live) {
    if (!drawFirst_.empty() && drawFirst_.back() + drawCount_.back() == first) drawCount_.back() += count;
    else drawFirst_.push_back(first), drawCount_.push_back(count);
  }
}

void BrickBuffers::compact() {
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  std::map<Mesher::BrickKey, Slot> slots;
  for (const auto& [key, s] : slots_) {
    Slot t = s;
    t.vBase = vertices.size() / kFloatsPerVertex;
    t.iBase = indices.size();
    vertices.insert(vertices.end(), vertices_.begin() + std::ptrdiff_t(s.vBase * kFloatsPerVertex),
                    vertices_.begin() + std::ptrdiff_t((s.vBase + s.vCap) * kFloatsPerVertex));
    for (std::size_t i = 0; i < 3 * s.triangles; ++i) indices.push_back(std::uint32_t(indices_[s.iBase + i] - s.vBase + t.vBase));
    indices.resize(t.iBase + t.iCap, 0);
    slots.emplace(key, t);
  }
  vertices_.swap(vertices), indices_.swap(indices), slots_.swap(slots);
  rebuilt_ = true;
}

}  // namespace blot::app::gui
