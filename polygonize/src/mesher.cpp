#include "blot/polygonize/mesher.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "blot/blobtree/error.h"
#include "blot/blobtree/json.h"
#include "mc_table.h"

namespace blot::polygonize {

using blobtree::Box3;
using blobtree::Vec3;

namespace {

constexpr int kB = Mesher::kBrick;
constexpr int kP = kB + 1;                 // lattice points per brick side
constexpr int kEdges = kP * kP * kP * 3;   // local edge ids
constexpr float kIso = 0.5f;

inline int pointIndex(int i, int j, int k) { return (k * kP + j) * kP + i; }
inline int edgeId(int i, int j, int k, int axis) { return pointIndex(i, j, k) * 3 + axis; }
inline void decodeEdge(int id, int& i, int& j, int& k, int& axis) {
  axis = id % 3;
  int p = id / 3;
  i = p % kP, j = (p / kP) % kP, k = p / (kP * kP);
}

// Per-thread scratch for meshing one brick.
struct Scratch {
  blobtree::Workspace ws;
  std::vector<float> x, y, z, v, gx, gy, gz, corner;
  std::vector<std::uint8_t> inside;
  std::vector<float> ta, ga, tb, gb, t, ax, ay, az, dx, dy, dz;
  std::vector<char> bisect, aInside, lastA;
  std::vector<std::uint32_t> active, still;
  std::vector<std::int32_t> vertexOfEdge = std::vector<std::int32_t>(kEdges, -1);
};

}  // namespace

struct Mesher::BrickMesh {
  std::vector<std::uint16_t> edge;  // local edge id of each vertex
  std::vector<Vec3f> pos, nrm, col;
  std::vector<std::array<std::uint32_t, 3>> tris;  // local vertex indices
  std::vector<std::pair<std::uint16_t, std::uint32_t>> byEdge;  // sorted: edge -> vertex
  // Ownership, fixed by the brick alone (assemble): a vertex belongs to the brick holding its
  // edge's lower end, unless the edge lies on the brick's upper face in another axis; then it
  // belongs to the neighbour across (slot: bit 0 +x, 1 +y, 2 +z), as that one's edge `nedge`.
  std::vector<std::int32_t> rank;    // the owned vertex's rank in the brick, or -1
  std::vector<std::uint8_t> slot;    // 0 for owned vertices
  std::vector<std::uint16_t> nedge;  // foreign vertices: the edge id in the neighbour
  std::uint32_t owned = 0;
};

void checkResolution(long long resolution, const std::string& option) {
  if (resolution < kMinResolution || resolution > kMaxResolution)
    throw Error(option + " must be between " + std::to_string(kMinResolution) + " and " +
                std::to_string(kMaxResolution) + " cells along the longest side (got " + std::to_string(resolution) +
                ")");
}

Mesher::Mesher(const blobtree::Tree& tree, const MeshOptions& options) : opt_(options) {
  const bool byCell = opt_.cellSize != 0;
  if (!byCell) checkResolution(opt_.resolution, "the mesh resolution");
  if (byCell && !(opt_.cellSize > 0 && std::isfinite(opt_.cellSize)))
    throw Error("the mesh cell size must be positive and finite (got " + blot::json::formatNumber(opt_.cellSize) + ")");
  Box3 b = tree.worldBounds();
  double longest = b.isEmpty() ? 1.0 : std::max({b.size().x, b.size().y, b.size().z});
  h_ = byCell ? opt_.cellSize : longest / opt_.resolution;
  if (!(h_ > 0) || !std::isfinite(h_)) throw Error("mesh cell size must be positive and finite");
  // A cell size must give a lattice in the resolution range: far below the scene's size it
  // would mean billions of cells, above half of it no surface (an octahedron at best).
  const double cells = longest / h_;
  if (byCell && (cells < kMinResolution || cells > kMaxResolution))
    throw Error("mesh cell size " + blot::json::formatNumber(h_) + " gives " + blot::json::formatNumber(cells) +
                " cells along the scene's longest side (" + blot::json::formatNumber(longest) + "); it must give " +
                std::to_string(kMinResolution) + " to " + std::to_string(kMaxResolution) + ", so a cell size between " +
                blot::json::formatNumber(longest / kMaxResolution) + " and " +
                blot::json::formatNumber(longest / kMinResolution));
  // The lattice's origin: the multiple of kOriginSpan cells nearest the scene's centre (0 for
  // scenes near the world's origin). Lattice points and vertices are floats relative to it,
  // so their spacing keeps float precision however far out the scene is.
  if (!b.isEmpty()) {
    const double span = kOriginSpan * h_, c[3] = {b.center().x, b.center().y, b.center().z};
    for (int a = 0; a < 3; ++a) origin_[a] = std::round(c[a] / span) * span;
  }
}

Mesher::~Mesher() = default;

void Mesher::compile(const blobtree::Tree& tree) {
  if (opt_.cache) {
    if (!caches_) caches_ = std::make_unique<CacheSet>(tree, h_);
    program_ = blobtree::Program::compile(tree, caches_->options());
    return;
  }
  program_ = blobtree::Program::compile(tree);
}

// ---- Discovery: bricks whose interval straddles the iso-value ------------------------------

std::vector<Mesher::BrickKey> Mesher::discover(const BrickKey& lo, const BrickKey& hi) {
  static tbb::enumerable_thread_specific<blobtree::Workspace> workspaces;
  std::atomic<std::size_t> tested{0};
  const double bs = kB * h_;
  // Recursive subdivision of the brick range [lo, hi]; halves run in parallel when large.
  // The output order (left half before right half) does not depend on the threads.
  std::function<std::vector<BrickKey>(BrickKey, BrickKey)> rec = [&](BrickKey a, BrickKey b) {
    Box3 box{origin_ + Vec3{a[0] * bs, a[1] * bs, a[2] * bs}, origin_ + Vec3{(b[0] + 1) * bs, (b[1] + 1) * bs, (b[2] + 1) * bs}};
    ++tested;
    auto [flo, fhi] = program_.interval(box, workspaces.local());
    std::vector<BrickKey> out;
    // Skip boxes entirely outside (f < iso) or entirely inside (f >= iso).
    if (fhi < kIso || flo >= kIso) return out;
    if (a == b) {
      out.push_back(a);
      return out;
    }
    // Split every axis longer than one brick in half (an octree step: fewer interval tests
    // than halving one axis at a time), children in a fixed order.
    std::vector<std::pair<BrickKey, BrickKey>> kids{{a, b}};
    for (int axis = 0; axis < 3; ++axis) {
      if (b[axis] == a[axis]) continue;
      std::int32_t mid = a[axis] + (b[axis] - a[axis]) / 2;
      std::vector<std::pair<BrickKey, BrickKey>> next;
      for (auto [ka, kb] : kids) {
        BrickKey kb1 = kb, ka2 = ka;
        kb1[axis] = mid, ka2[axis] = mid + 1;
        next.push_back({ka, kb1});
        next.push_back({ka2, kb});
      }
      kids.swap(next);
    }
    std::vector<std::vector<BrickKey>> parts(kids.size());
    long volume = long(b[0] - a[0] + 1) * (b[1] - a[1] + 1) * (b[2] - a[2] + 1);
    auto run = [&](std::size_t i) { parts[i] = rec(kids[i].first, kids[i].second); };
    if (volume > 64) tbb::parallel_for(std::size_t(0), kids.size(), run);
    else for (std::size_t i = 0; i < kids.size(); ++i) run(i);
    for (auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
  };
  std::vector<BrickKey> keys = rec(lo, hi);
  stats_.regionsTested = tested;
  return keys;
}

// ---- Meshing one brick -----------------------------------------------------------------------

namespace {

// Points relative to the lattice's origin, as the program takes them.
blobtree::PointsSoA latticePoints(const Scratch& s, std::size_t n, const Vec3& origin) {
  return {s.x.data(), s.y.data(), s.z.data(), n, origin};
}

std::shared_ptr<const Mesher::BrickMesh> meshBrick(const Mesher::BrickKey& key, double h, const Vec3& origin,
                                                   const blobtree::Program& prog,
                                                   const MeshOptions& opt, Scratch& s) {
  const double ox = key[0] * kB * h, oy = key[1] * kB * h, oz = key[2] * kB * h;
  Box3 box{origin + Vec3{ox, oy, oz}, origin + Vec3{ox + kB * h, oy + kB * h, oz + kB * h}};
  // Lattice coordinates relative to the origin as floats, exactly as every brick sharing them
  // computes them.
  float lx[kP], ly[kP], lz[kP];
  for (int i = 0; i < kP; ++i) lx[i] = float(ox + i * h), ly[i] = float(oy + i * h), lz[i] = float(oz + i * h);

  // 1. Sample the 9^3 lattice points of the brick in one batch.
  const int np = kP * kP * kP;
  s.x.resize(np), s.y.resize(np), s.z.resize(np), s.corner.resize(np), s.inside.resize(np);
  for (int k = 0; k < kP; ++k)
    for (int j = 0; j < kP; ++j)
      for (int i = 0; i < kP; ++i) {
        int p = pointIndex(i, j, k);
        s.x[p] = lx[i], s.y[p] = ly[j], s.z[p] = lz[k];
      }
  // The program is specialised to the brick once, for all of the brick's evaluations.
  prog.prepareBox(box, s.ws);
  prog.evaluatePrepared(latticePoints(s, std::size_t(np), origin), {s.corner.data()}, s.ws);
  int insideCount = 0;
  for (int p = 0; p < np; ++p) insideCount += s.inside[p] = s.corner[p] >= kIso;
  auto out = std::make_shared<Mesher::BrickMesh>();
  if (insideCount == 0 || insideCount == np) return out;  // no sign change: no surface here
  const float* corner = s.corner.data();

  // 2. Triangles of every cell from the case table, with one vertex per crossed lattice edge.
  //    Corner and edge offsets relative to a cell's lower corner, in lattice indices.
  static const auto deltas = [] {
    std::array<int, 8 + 12> d{};
    for (int c = 0; c < 8; ++c) d[c] = (c & 1) + kP * ((c >> 1) & 1) + kP * kP * ((c >> 2) & 1);
    for (int e = 0; e < 12; ++e) d[8 + e] = d[detail::edgeCorners(e)[0]] * 3 + e / 4;
    return d;
  }();
  const auto& table = detail::mcTable();
  const std::uint8_t* in = s.inside.data();
  for (int k = 0; k < kB; ++k)
    for (int j = 0; j < kB; ++j)
      for (int i = 0; i < kB; ++i) {
        const int base = pointIndex(i, j, k);
        int mask = 0;
        for (int c = 0; c < 8; ++c) mask |= in[base + deltas[c]] << c;
        if (mask == 0 || mask == 255) continue;
        for (const auto& t : table[mask].triangles) {
          std::array<std::uint32_t, 3> tri;
          for (int q = 0; q < 3; ++q) {
            int id = base * 3 + deltas[8 + t[q]];
            std::int32_t& vi = s.vertexOfEdge[id];
            if (vi < 0) {
              vi = std::int32_t(out->edge.size());
              out->edge.push_back(std::uint16_t(id));
            }
            tri[q] = std::uint32_t(vi);
          }
          out->tris.push_back(tri);
        }
      }
  for (std::uint16_t id : out->edge) s.vertexOfEdge[id] = -1;  // reset the scratch table

  // 3. Place each vertex on its edge by Illinois steps (regula falsi that halves the stale
  //    end's value) on the true field, safeguarded by bisection whenever a step fails to
  //    halve the bracket (regula falsi crawls at CSG creases, where the field has a kink).
  //    All unconverged edges of the brick are evaluated together in one batch per step.
  const std::size_t nv = out->edge.size();
  s.ta.resize(nv), s.ga.resize(nv), s.tb.resize(nv), s.gb.resize(nv), s.t.resize(nv);
  s.ax.resize(nv), s.ay.resize(nv), s.az.resize(nv), s.dx.resize(nv), s.dy.resize(nv), s.dz.resize(nv);
  s.bisect.assign(nv, 0), s.aInside.resize(nv), s.active.resize(nv), s.lastA.assign(nv, 2);
  float *ta = s.ta.data(), *ga = s.ga.data(), *tb = s.tb.data(), *gb = s.gb.data(), *t = s.t.data();
  float *ax = s.ax.data(), *ay = s.ay.data(), *az = s.az.data(), *dx = s.dx.data(), *dy = s.dy.data(), *dz = s.dz.data();
  char *bisect = s.bisect.data(), *aInside = s.aInside.data(), *lastA = s.lastA.data();
  std::vector<std::uint32_t>& active = s.active;
  std::vector<std::uint32_t>& still = s.still;
  for (std::size_t v = 0; v < nv; ++v) {
    int i, j, k, axis;
    decodeEdge(out->edge[v], i, j, k, axis);
    int bi = i + (axis == 0), bj = j + (axis == 1), bk = k + (axis == 2);
    ax[v] = lx[i], ay[v] = ly[j], az[v] = lz[k];
    dx[v] = lx[bi] - lx[i], dy[v] = ly[bj] - ly[j], dz[v] = lz[bk] - lz[k];
    float fa = corner[pointIndex(i, j, k)], fb = corner[pointIndex(bi, bj, bk)];
    ta[v] = 0, ga[v] = fa - kIso, tb[v] = 1, gb[v] = fb - kIso;
    aInside[v] = fa >= kIso;
    // Start from the linear guess.
    t[v] = ga[v] / (ga[v] - gb[v]);
    active[v] = std::uint32_t(v);
  }
  s.x.resize(std::max<std::size_t>(nv, s.x.size())), s.y.resize(s.x.size()), s.z.resize(s.x.size());
  s.v.resize(s.x.size());
  const int maxSteps = std::max(opt.refineSteps, 0) * 3;
  for (int step = 0; step < maxSteps && !active.empty(); ++step) {
    const std::size_t na = active.size();
    for (std::size_t q = 0; q < na; ++q) {
      std::uint32_t v = active[q];
      s.x[q] = ax[v] + t[v] * dx[v], s.y[q] = ay[v] + t[v] * dy[v], s.z[q] = az[v] + t[v] * dz[v];
    }
    prog.evaluatePrepared(latticePoints(s, na, origin), {s.v.data()}, s.ws);
    still.clear();
    for (std::size_t q = 0; q < na; ++q) {
      std::uint32_t v = active[q];
      float g = s.v[q] - kIso, width = tb[v] - ta[v];
      // Keep the bracket: the end with the same sign as g moves to t. When the same end
      // moves twice in a row, halve the other end's value (Illinois), so the stale end
      // cannot hold the secant back.
      bool moveA = (g >= 0) == (ga[v] >= 0);
      if (moveA) {
        ta[v] = t[v], ga[v] = g;
        if (lastA[v] == 1) gb[v] *= 0.5f;
      } else {
        tb[v] = t[v], gb[v] = g;
        if (lastA[v] == 0) ga[v] *= 0.5f;
      }
      lastA[v] = moveA;
      // Converged: on the surface to 1e-6 in value, or within 1e-3 of a cell.
      if (std::abs(g) <= 1e-6f || tb[v] - ta[v] <= 1e-3f) continue;
      bisect[v] = (tb[v] - ta[v]) > 0.5f * width;
      float den = ga[v] - gb[v];
      float tn = den != 0 ? ta[v] + ga[v] / den * (tb[v] - ta[v]) : 0.5f * (ta[v] + tb[v]);
      t[v] = bisect[v] || !(tn > ta[v] && tn < tb[v]) ? 0.5f * (ta[v] + tb[v]) : tn;
      still.push_back(v);
    }
    active.swap(still);
  }
  // Keep vertices strictly inside their edges so no triangle collapses onto a lattice point.
  for (std::size_t v = 0; v < nv; ++v) t[v] = std::clamp(t[v], 1e-3f, 1 - 1e-3f);
  for (std::size_t v = 0; v < nv; ++v)
    s.x[v] = ax[v] + t[v] * dx[v], s.y[v] = ay[v] + t[v] * dy[v], s.z[v] = az[v] + t[v] * dz[v];
  out->pos.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) out->pos[v] = {s.x[v], s.y[v], s.z[v]};

  // 4. Normals from the gradient (the field increases inwards), colours from the field.
  if (opt.normals) {
    s.gx.resize(nv), s.gy.resize(nv), s.gz.resize(nv);
    prog.evaluatePrepared(latticePoints(s, nv, origin), {s.v.data(), s.gx.data(), s.gy.data(), s.gz.data()}, s.ws);
    out->nrm.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      float nx = -s.gx[v], ny = -s.gy[v], nz = -s.gz[v];
      float l = std::sqrt(nx * nx + ny * ny + nz * nz);
      if (!(l > 1e-20f)) {
        // No gradient (a saturated or flat spot): point along the edge, inside to outside.
        float sign = aInside[v] ? 1.f : -1.f;
        nx = dx[v] * sign, ny = dy[v] * sign, nz = dz[v] * sign;
        l = std::sqrt(nx * nx + ny * ny + nz * nz);
      }
      out->nrm[v] = {nx / l, ny / l, nz / l};
    }
  }
  if (opt.colors) {
    out->col.resize(nv);
    s.gx.resize(nv), s.gy.resize(nv), s.gz.resize(nv);
    prog.colorsPrepared(latticePoints(s, nv, origin), s.gx.data(), s.gy.data(), s.gz.data(), s.ws);
    for (std::size_t v = 0; v < nv; ++v) out->col[v] = {s.gx[v], s.gy[v], s.gz[v]};
  }
  out->byEdge.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) out->byEdge[v] = {out->edge[v], std::uint32_t(v)};
  std::sort(out->byEdge.begin(), out->byEdge.end());
  out->rank.assign(nv, -1), out->slot.assign(nv, 0), out->nedge.assign(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    int i, j, k, axis;
    decodeEdge(out->edge[v], i, j, k, axis);
    if (i < kB && j < kB && k < kB) {
      out->rank[v] = std::int32_t(out->owned++);
      continue;
    }
    out->slot[v] = std::uint8_t((i == kB ? 1 : 0) | (j == kB ? 2 : 0) | (k == kB ? 4 : 0));
    out->nedge[v] = std::uint16_t(edgeId(i == kB ? 0 : i, j == kB ? 0 : j, k == kB ? 0 : k, axis));
  }
  return out;
}

}  // namespace

void Mesher::meshBricks(const std::vector<BrickKey>& keys) {
  static tbb::enumerable_thread_specific<Scratch> scratch;
  std::vector<std::shared_ptr<const BrickMesh>> results(keys.size());
  // Chunks, so that progress is reported (and cancellation checked) on the calling thread.
  const std::size_t chunks = opt_.progress ? 20 : 1;
  for (std::size_t c = 0; c < chunks; ++c) {
    std::size_t b = keys.size() * c / chunks, e = keys.size() * (c + 1) / chunks;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(b, e, 4), [&](const tbb::blocked_range<std::size_t>& r) {
      Scratch& s = scratch.local();
      for (std::size_t i = r.begin(); i != r.end(); ++i)
        results[i] = meshBrick(keys[i], h_, origin_, program_, opt_, s);
    });
    if (opt_.progress && !opt_.progress(double(c + 1) / double(chunks))) throw Error("cancelled");
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (results[i]->tris.empty()) bricks_.erase(keys[i]);
    else bricks_[keys[i]] = results[i];
  }
  stats_.bricksMeshed = keys.size();
}

// ---- Assembly: weld shared vertices by lattice edge, in brick order ---------------------------

namespace {

using BrickMap = std::map<Mesher::BrickKey, std::shared_ptr<const Mesher::BrickMesh>>;

const Mesher::BrickMesh* findBrick(const BrickMap& m, const Mesher::BrickKey& k) {
  auto it = m.find(k);
  return it == m.end() ? nullptr : it->second.get();
}

// The vertex on local edge `e` of a brick, or -1.
std::int64_t vertexOnEdge(const Mesher::BrickMesh* m, std::uint16_t e) {
  if (!m) return -1;
  auto it = std::lower_bound(m->byEdge.begin(), m->byEdge.end(), std::pair<std::uint16_t, std::uint32_t>{e, 0});
  return it != m->byEdge.end() && it->first == e ? std::int64_t(it->second) : -1;
}

// The brick holding foreign vertex v of the brick at `key`.
Mesher::BrickKey ownerOf(const Mesher::BrickKey& key, const Mesher::BrickMesh& m, std::size_t v) {
  Mesher::BrickKey o = key;
  o[0] += m.slot[v] & 1, o[1] += (m.slot[v] >> 1) & 1, o[2] += (m.slot[v] >> 2) & 1;
  return o;
}

}  // namespace

void Mesher::assemble() {
  std::vector<const BrickKey*> keys;
  std::vector<const BrickMesh*> meshes;
  for (const auto& [k, m] : bricks_) keys.push_back(&k), meshes.push_back(m.get());
  const std::size_t nb = keys.size();
  // Offsets of each brick's owned vertices and its triangles, in brick order.
  std::vector<std::uint32_t> vOffset(nb + 1, 0), tOffset(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    vOffset[b + 1] = vOffset[b] + meshes[b]->owned;
    tOffset[b + 1] = tOffset[b] + std::uint32_t(meshes[b]->tris.size());
  }
  auto brickIndex = [&](const BrickKey& k) -> std::int64_t {
    auto it = std::lower_bound(keys.begin(), keys.end(), k, [](const BrickKey* a, const BrickKey& x) { return *a < x; });
    return (it != keys.end() && **it == k) ? std::int64_t(it - keys.begin()) : -1;
  };
  // Every vertex's global index: an owned one's from its rank; a foreign one's from its owner
  // (the neighbours found once per brick), by its edge there.
  std::vector<std::vector<std::uint32_t>> global(nb);
  std::atomic<std::size_t> misses{0};
  std::vector<std::vector<std::size_t>> missing(nb);
  tbb::parallel_for(std::size_t(0), nb, [&](std::size_t b) {
    const BrickMesh& m = *meshes[b];
    std::int64_t neighbour[8];
    for (int q = 1; q < 8; ++q) {
      BrickKey ok = *keys[b];
      ok[0] += q & 1, ok[1] += (q >> 1) & 1, ok[2] += (q >> 2) & 1;
      neighbour[q] = brickIndex(ok);
    }
    global[b].resize(m.edge.size());
    for (std::size_t v = 0; v < m.edge.size(); ++v) {
      if (m.rank[v] >= 0) {
        global[b][v] = vOffset[b] + std::uint32_t(m.rank[v]);
        continue;
      }
      const std::int64_t ob = neighbour[m.slot[v]];
      const std::uint16_t oe = m.nedge[v];
      bool found = false;
      if (ob >= 0) {
        const BrickMesh& o = *meshes[std::size_t(ob)];
        if (const std::int64_t j = vertexOnEdge(&o, oe); j >= 0) {
          global[b][v] = vOffset[std::size_t(ob)] + std::uint32_t(o.rank[std::size_t(j)]);
          found = true;
        }
      }
      if (!found) ++misses, missing[b].push_back(v);
    }
  });
  // Into the previous mesh's buffers: every element is overwritten below, and an update that
  // changes a few bricks keeps the sizes about the same, so the arrays are neither reallocated
  // nor cleared (a fresh mesh's zero-filling and page faults were a tenth of a 64-blob mesh).
  Mesh& m = mesh_;
  m.origin = origin_;
  std::size_t nv = vOffset[nb];
  m.positions.resize(nv);
  if (opt_.normals) m.normals.resize(nv);
  if (opt_.colors) m.colors.resize(nv);
  m.triangles.resize(tOffset[nb]);
  tbb::parallel_for(std::size_t(0), nb, [&](std::size_t b) {
    const BrickMesh& bm = *meshes[b];
    for (std::size_t v = 0; v < bm.edge.size(); ++v) {
      if (bm.rank[v] < 0) continue;
      std::uint32_t g = global[b][v];
      m.positions[g] = bm.pos[v];
      if (opt_.normals) m.normals[g] = bm.nrm[v];
      if (opt_.colors) m.colors[g] = bm.col[v];
    }
  });
  // A vertex whose owner lacks it (should not happen) gets its own copy, so nothing dangles.
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t v : missing[b]) {
      global[b][v] = std::uint32_t(m.positions.size());
      m.positions.push_back(meshes[b]->pos[v]);
      if (opt_.normals) m.normals.push_back(meshes[b]->nrm[v]);
      if (opt_.colors) m.colors.push_back(meshes[b]->col[v]);
    }
  tbb::parallel_for(std::size_t(0), nb, [&](std::size_t b) {
    const BrickMesh& bm = *meshes[b];
    for (std::size_t t = 0; t < bm.tris.size(); ++t) {
      const auto& tr = bm.tris[t];
      m.triangles[tOffset[b] + t] = {global[b][tr[0]], global[b][tr[1]], global[b][tr[2]]};
    }
  });
  stats_.seamMisses = misses;
  stats_.bricks = nb;
  noteChanges();
}


// Which pieces differ from the previous assembly's: those of the bricks re-meshed or new. A
// kept brick's piece is as it was: its seam vertices from a re-meshed neighbour lie on their
// shared face, which the dirty box can change only by meeting it, and then the kept brick's
// closed box meets the dirty box too and it is re-meshed as well.
void Mesher::noteChanges() {
  changes_.all = false, changes_.changed.clear(), changes_.removed.clear();
  auto a = bricks_.begin(), b = assembled_.begin();
  while (a != bricks_.end() || b != assembled_.end()) {
    if (b == assembled_.end() || (a != bricks_.end() && a->first < b->first)) {
      changes_.changed.push_back(a->first), ++a;
    } else if (a == bricks_.end() || b->first < a->first) {
      changes_.removed.push_back(b->first), ++b;
    } else {
      if (a->second != b->second) changes_.changed.push_back(a->first);
      ++a, ++b;
    }
  }
  assembled_ = bricks_;
}

std::vector<Mesher::BrickKey> Mesher::bricks() const {
  std::vector<BrickKey> keys;
  keys.reserve(assembled_.size());
  for (const auto& [k, m] : assembled_) keys.push_back(k);
  return keys;
}

Mesh Mesher::piece(const BrickKey& key) const {
  Mesh p;
  p.origin = mesh_.origin;
  const BrickMesh* m = findBrick(assembled_, key);
  if (!m) return p;
  // The brick's own vertices and triangles; a seam vertex it shares takes its owner's values,
  // as in the assembled mesh (its own copy only where the owner lacks it, as there).
  p.positions = m->pos, p.triangles = m->tris;
  if (opt_.normals) p.normals = m->nrm;
  if (opt_.colors) p.colors = m->col;
  for (std::size_t v = 0; v < m->edge.size(); ++v) {
    if (m->rank[v] >= 0) continue;
    const BrickMesh* o = findBrick(assembled_, ownerOf(key, *m, v));
    const std::int64_t j = vertexOnEdge(o, m->nedge[v]);
    if (j < 0) continue;
    p.positions[v] = o->pos[std::size_t(j)];
    if (opt_.normals) p.normals[v] = o->nrm[std::size_t(j)];
    if (opt_.colors) p.colors[v] = o->col[std::size_t(j)];
  }
  return p;
}

// ---- Entry points ------------------------------------------------------------------------------

namespace {

Mesher::BrickKey brickOf(const Vec3& p, double bs, bool upper) {
  Mesher::BrickKey k;
  for (int a = 0; a < 3; ++a) {
    double f = std::floor(p[a] / bs);
    if (!upper && f * bs == p[a]) f -= 1;  // a box starting on a brick face also touches the brick below
    k[a] = std::int32_t(std::clamp(f, -1e9, 1e9));
  }
  return k;
}

}  // namespace

const Mesh& Mesher::remesh(const blobtree::Tree& tree) {
  caches_.reset();  // a full re-mesh starts from empty caches
  compile(tree);
  bricks_.clear();
  Box3 b = tree.worldBounds();
  if (b.isEmpty()) {
    mesh_ = Mesh{};
    mesh_.origin = origin_;
    if (opt_.normals) mesh_.normals.clear();
    stats_ = {};
    assembled_.clear();
    changes_ = Changes{true, {}, {}};
    return mesh_;
  }
  // One cell of padding: the support's edge is where the field reaches 0, and the lattice
  // must close the surface beyond it.
  b = b.grown(h_);
  const double bs = kB * h_;
  std::vector<BrickKey> keys = discover(brickOf(b.lo - origin_, bs, false), brickOf(b.hi - origin_, bs, true));
  meshBricks(keys);
  assemble();
  changes_.all = true;
  return mesh_;
}

const Mesh& Mesher::update(const blobtree::Tree& tree, const Box3& dirty) {
  // Caches first: they drop the bricks the edit touched and recompile their subtrees.
  if (opt_.cache && caches_) caches_->update(tree, dirty);
  compile(tree);
  if (dirty.isEmpty()) {
    stats_.bricksMeshed = 0;
    changes_ = Changes{};
    return mesh_;
  }
  const double bs = kB * h_;
  // Every brick whose closed box meets the dirty box may change; the new field's bounds
  // limit where new bricks can appear.
  Box3 region = dirty.grown(1e-9 * (1 + bs));
  Box3 wb = tree.worldBounds();
  BrickKey lo = brickOf(region.lo - origin_, bs, false), hi = brickOf(region.hi - origin_, bs, true);
  for (auto it = bricks_.begin(); it != bricks_.end();) {
    const BrickKey& k = it->first;
    bool in = k[0] >= lo[0] && k[0] <= hi[0] && k[1] >= lo[1] && k[1] <= hi[1] && k[2] >= lo[2] && k[2] <= hi[2];
    it = in ? bricks_.erase(it) : std::next(it);
  }
  std::vector<BrickKey> keys;
  if (!wb.isEmpty()) {
    Box3 clip = region.intersected(wb.grown(h_));
    if (!clip.isEmpty()) {
      BrickKey a = brickOf(clip.lo - origin_, bs, false), b = brickOf(clip.hi - origin_, bs, true);
      for (int i = 0; i < 3; ++i) a[i] = std::max(a[i], lo[i]), b[i] = std::min(b[i], hi[i]);
      if (a[0] <= b[0] && a[1] <= b[1] && a[2] <= b[2]) keys = discover(a, b);
    }
  }
  meshBricks(keys);
  assemble();
  return mesh_;
}

Mesh polygonize(const blobtree::Tree& tree, const MeshOptions& options) {
  Mesher m(tree, options);
  return m.remesh(tree);
}

}  // namespace blot::polygonize
