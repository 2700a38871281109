#include "blot/render/renderer.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>

#include "blot/blobtree/error.h"
#include "blot/blobtree/json_reader.h"
#include "blot/blobtree/program.h"
#include "blot/polygonize/mesher.h"
#include "blot/view/surface_query.h"

namespace blot::render {

using blobtree::Box3;
using blobtree::Node;
using blobtree::NodeId;
using blobtree::Program;
using blobtree::Tree;
using view::FieldTracer;
using view::Ray;
using view::TraceHit;
using view::TraceRay;

// ---- Lights --------------------------------------------------------------------------------

std::vector<Light> defaultLights(const blobtree::Camera& camera) {
  view::View v;
  v.camera = camera;
  view::ViewRays rays(v);
  // Camera space (x right, y up, z towards the viewer) to world.
  auto world = [&](Vec3 d) { return blobtree::normalize(rays.right() * d.x + rays.up() * d.y - rays.forward() * d.z); };
  return {{world({-0.5, 0.7, 0.55}), {1.0, 0.97, 0.92}, 0.85, true},   // key: upper left, front
          {world({0.8, 0.1, 0.45}), {0.85, 0.9, 1.0}, 0.30, false},    // fill: right
          {world({0.1, 0.4, -0.9}), {1.0, 1.0, 1.0}, 0.35, false}};   // rim: behind
}

std::vector<Light> readLights(const json::Value& v, const blobtree::Camera& camera, const std::string& file) {
  if (v.isNull()) return defaultLights(camera);
  json::Reader r(file);
  r.expectType(v, json::Type::Array, "lights");
  view::View view;
  view.camera = camera;
  view::ViewRays rays(view);
  std::vector<Light> out;
  for (std::size_t i = 0; i < v.array.size(); ++i) {
    const json::Value& l = v.array[i];
    const std::string what = "lights[" + std::to_string(i) + "]";
    r.expectType(l, json::Type::Object, what);
    r.onlyKeys(l, {"direction", "color", "intensity", "shadows", "space"}, what);
    Light light;
    const json::Value& dv = r.require(l, "direction", what);
    Vec3 d = r.vec3(dv, what + ".direction");
    // Scale by the largest component first, so tiny or huge (finite) vectors are fine.
    const double big = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    if (!(big > 0)) r.fail(dv, what + ".direction must be a non-zero vector");
    d = d / big;
    if (const json::Value* s = l.find("space")) {
      std::string sp = r.str(*s, what + ".space");
      if (sp == "camera") d = rays.right() * d.x + rays.up() * d.y - rays.forward() * d.z;
      else if (sp != "world") r.fail(*s, what + ".space must be \"world\" or \"camera\"");
    }
    light.direction = blobtree::normalize(d);
    if (const json::Value* c = l.find("color")) {
      light.color = r.vec3(*c, what + ".color");
      for (int k = 0; k < 3; ++k)
        if (!(light.color[k] >= 0 && light.color[k] <= 1)) r.fail(*c, what + ".color components must be in [0, 1]");
    }
    if (const json::Value* k = l.find("intensity")) {
      light.intensity = r.number(*k, what + ".intensity");
      if (!(light.intensity >= 0 && light.intensity <= 100)) r.fail(*k, what + ".intensity must be in [0, 100]");
    }
    if (const json::Value* s = l.find("shadows")) {
      r.expectType(*s, json::Type::Bool, what + ".shadows");
      light.shadows = s->boolean;
    }
    out.push_back(light);
  }
  return out;
}

// ---- Embree device and scene ---------------------------------------------------------------

namespace {

// Embree reports errors through a callback; keep the first message and turn it into ours.
struct Device {
  RTCDevice device = nullptr;
  std::mutex mutex;
  std::string error;

  Device() {
    device = rtcNewDevice(nullptr);
    if (!device) throw Error("Embree: cannot create a device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(
        device,
        [](void* self, RTCError code, const char* str) {
          auto* d = static_cast<Device*>(self);
          std::lock_guard lock(d->mutex);
          if (d->error.empty()) d->error = "Embree error " + std::to_string(int(code)) + (str ? std::string(": ") + str : "");
        },
        this);
  }
  ~Device() { rtcReleaseDevice(device); }
  void check(const char* what) {
    std::lock_guard lock(mutex);
    if (!error.empty()) throw Error(std::string(what) + ": " + error);
  }
};

// Where a ray meets a box: [t0, t1] within [tmin, tmax]; false when it misses.
bool rayBox(const Vec3& o, const Vec3& d, const Box3& b, double tmin, double tmax, double& t0, double& t1) {
  t0 = tmin, t1 = tmax;
  return blobtree::clipRayToBox(o, d, b, t0, t1);
}

// An Embree ray-hit record for a ray over [0, inf), in a scene whose geometry is relative to
// `origin` (a far mesh's origin; float coordinates of the whole world would be coarse there).
RTCRayHit rayHit(const Ray& r, const Vec3& origin = {}) {
  RTCRayHit rh{};
  const Vec3 o = r.origin - origin;
  rh.ray.org_x = float(o.x), rh.ray.org_y = float(o.y), rh.ray.org_z = float(o.z);
  rh.ray.dir_x = float(r.dir.x), rh.ray.dir_y = float(r.dir.y), rh.ray.dir_z = float(r.dir.z);
  rh.ray.tnear = 0, rh.ray.tfar = INFINITY, rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// Lane k of a packet of 16 rays: origin (relative to the geometry's origin), unit direction,
// over [0, tfar].
void setLane(RTCRay16& r, std::size_t k, const Vec3& origin, const Vec3& dir, float tfar) {
  r.org_x[k] = float(origin.x), r.org_y[k] = float(origin.y), r.org_z[k] = float(origin.z);
  r.dir_x[k] = float(dir.x), r.dir_y[k] = float(dir.y), r.dir_z[k] = float(dir.z);
  r.tnear[k] = 0, r.tfar[k] = tfar, r.time[k] = 0;
  r.mask[k] = ~0u, r.id[k] = unsigned(k), r.flags[k] = 0;
}

// Per-pixel random streams (splitmix64), independent of the tile order and thread count.
using blobtree::splitmix64;
double uniform(std::uint64_t& s) { return double((s = splitmix64(s)) >> 11) * 0x1.0p-53; }

// An orthonormal basis around n (Duff et al. 2017, "Building an orthonormal basis, revisited").
void basis(const Vec3& n, Vec3& t, Vec3& b) {
  double sign = std::copysign(1.0, n.z);
  double a = -1 / (sign + n.z), c = n.x * n.y * a;
  t = {1 + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

}  // namespace

// A hit record shared by both geometry paths.
struct SurfaceHit {
  bool hit = false;
  double t = 0;
  Vec3 point, normal, albedo;
};

struct Renderer::Impl {
  RenderOptions options;
  Device device;
  RTCScene scene = nullptr;
  const Tree* tree = nullptr;
  Program program;
  Box3 bounds;
  double diag = 1;
  // Mesh path.
  std::shared_ptr<const polygonize::Mesh> mesh = std::make_shared<const polygonize::Mesh>();
  // Exact path: leaf boxes and the field tracer.
  std::vector<Box3> leaves;
  std::unique_ptr<FieldTracer> tracer;
  std::atomic<std::uint64_t> fieldSamples{0};

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }

  double bias() const { return 2e-4 * diag; }

  // Mesh path: the given mesh, or the tree meshed at the options' resolution.
  void buildMesh(std::shared_ptr<const polygonize::Mesh> given) {
    if (given) {
      mesh = std::move(given);
    } else {
      polygonize::MeshOptions mo;
      mo.resolution = options.meshResolution;
      mesh = std::make_shared<const polygonize::Mesh>(polygonize::polygonize(*tree, mo));
    }
    RTCGeometry g = rtcNewGeometry(device.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), std::max<std::size_t>(mesh->vertexCount(), 1)));
    auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), mesh->triangleCount()));
    device.check("building the mesh scene");
    for (std::size_t i = 0; i < mesh->vertexCount(); ++i)
      v[3 * i] = mesh->positions[i].x, v[3 * i + 1] = mesh->positions[i].y, v[3 * i + 2] = mesh->positions[i].z;
    for (std::size_t i = 0; i < mesh->triangleCount(); ++i)
      for (int k = 0; k < 3; ++k) ix[3 * i + k] = mesh->triangles[i][k];
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }

  // Exact path: one user primitive per world box of a primitive node; the intersect callback
  // reports where a ray enters the box, so the BVH answers "where does this ray first meet
  // any primitive's support".
  void buildLeaves() {
    for (NodeId id : tree->subtree(tree->root()))
      if (blobtree::isPrimitive(tree->node(id).type)) {
        Box3 b = tree->worldBounds(id).intersected(bounds);
        if (!b.isEmpty()) leaves.push_back(b);
      }
    if (leaves.empty()) return;
    RTCGeometry g = rtcNewGeometry(device.device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, unsigned(leaves.size()));
    rtcSetGeometryUserData(g, this);
    rtcSetGeometryBoundsFunction(
        g,
        [](const RTCBoundsFunctionArguments* a) {
          const Box3& b = static_cast<Impl*>(a->geometryUserPtr)->leaves[a->primID];
          *a->bounds_o = RTCBounds{float(b.lo.x), float(b.lo.y), float(b.lo.z), 0,
                                   float(b.hi.x), float(b.hi.y), float(b.hi.z), 0};
        },
        nullptr);
    rtcSetGeometryIntersectFunction(g, [](const RTCIntersectFunctionNArguments* a) {
      if (a->N != 1 || !a->valid[0]) return;
      auto* rh = reinterpret_cast<RTCRayHit*>(a->rayhit);
      const Box3& b = static_cast<Impl*>(a->geometryUserPtr)->leaves[a->primID];
      double t0, t1;
      Vec3 o{rh->ray.org_x, rh->ray.org_y, rh->ray.org_z}, d{rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z};
      if (!rayBox(o, d, b, rh->ray.tnear, rh->ray.tfar, t0, t1) || !(t0 < rh->ray.tfar)) return;
      rh->ray.tfar = float(t0);
      rh->hit.geomID = a->geomID;
      rh->hit.primID = a->primID;
      rh->hit.u = rh->hit.v = 0;
      rh->hit.Ng_x = rh->hit.Ng_y = 0, rh->hit.Ng_z = 1;
    });
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }

  // Mesh path: up to 16 rays as one Embree packet (neighbouring pixels or one light's shadow
  // rays from neighbouring hits are coherent, and a packet traverses the BVH once for all).
  void intersectMesh16(const Ray* r, std::size_t n, SurfaceHit* out) const {
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (std::size_t k = 0; k < 16; ++k) {
      const Ray& ray = r[std::min(k, n - 1)];
      valid[k] = k < n ? -1 : 0;
      setLane(rh.ray, k, ray.origin - mesh->origin, ray.dir, INFINITY);  // the mesh's vertices are relative to its origin
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, scene, &ctx, &rh);
    for (std::size_t k = 0; k < n; ++k) {
      SurfaceHit& h = out[k];
      h = {};
      if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
      h.hit = true;
      h.t = rh.ray.tfar[k];
      h.point = r[k].at(h.t);
      // Normal and colour interpolated from the triangle's vertices (barycentric u, v).
      const auto& tri = mesh->triangles[rh.hit.primID[k]];
      const double u = rh.hit.u[k], v = rh.hit.v[k], w = 1 - u - v;
      auto lerp = [&](const std::vector<polygonize::Vec3f>& a) {
        const auto &p0 = a[tri[0]], &p1 = a[tri[1]], &p2 = a[tri[2]];
        return Vec3{w * p0.x + u * p1.x + v * p2.x, w * p0.y + u * p1.y + v * p2.y, w * p0.z + u * p1.z + v * p2.z};
      };
      const Vec3 ng = blobtree::normalize(Vec3{rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]});
      h.normal = mesh->normals.empty() ? ng : blobtree::normalize(lerp(mesh->normals));
      h.albedo = mesh->colors.empty() ? blobtree::kDefaultColor : lerp(mesh->colors);
    }
  }

  // Mesh path: whether each of up to 16 rays (origin, unit direction, length) is blocked, as
  // one packet; `coherent` for rays sharing a direction (shadows).
  void occludedMesh16(const TraceRay* r, std::size_t n, char* out, bool coherent) const {
    alignas(64) RTCRay16 ray;
    alignas(64) int valid[16];
    for (std::size_t k = 0; k < 16; ++k) {
      const TraceRay& q = r[std::min(k, n - 1)];
      valid[k] = k < n ? -1 : 0;
      setLane(ray, k, q.origin - mesh->origin, q.dir, float(q.tmax));
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    rtcOccluded16(valid, scene, &ctx, &ray);
    for (std::size_t k = 0; k < n; ++k) out[k] = ray.tfar[k] < 0;
  }

  // Exact path, a batch of rays: Embree finds each ray's first leaf; the tracer marches the
  // field from there to the end of the scene's box. `width` and `spread` are the rays'
  // footprint (TraceRay).
  void intersectExact(const std::vector<Ray>& rays, std::vector<SurfaceHit>& out, double width, double spread) {
    out.assign(rays.size(), {});
    std::vector<TraceRay> tr;
    std::vector<std::size_t> which;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Ray& r = rays[i];
      double b0, b1;
      if (leaves.empty() || !rayBox(r.origin, r.dir, bounds, 0, INFINITY, b0, b1)) continue;
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      RTCRayHit rh = rayHit(r);
      rtcIntersect1(scene, &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      // Start a little before the (float) box entry; the field is 0 there anyway.
      tr.push_back({r.origin, r.dir, std::max(0.0, double(rh.ray.tfar) - bias()), b1, width, spread});
      which.push_back(i);
    }
    std::vector<TraceHit> hits(tr.size());
    fieldSamples += tracer->trace(tr, hits, /*wantSurface=*/true);
    for (std::size_t k = 0; k < tr.size(); ++k) {
      if (!hits[k].hit) continue;
      SurfaceHit& h = out[which[k]];
      h.hit = true;
      h.t = hits[k].t;
      h.point = hits[k].point;
      h.normal = hits[k].normal;
      h.albedo = hits[k].color;
    }
  }

  void occludedExact(const std::vector<TraceRay>& rays, std::vector<char>& out) {
    std::vector<TraceHit> hits(rays.size());
    fieldSamples += tracer->trace(rays, hits, /*wantSurface=*/false);
    out.resize(rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) out[i] = hits[i].hit;
  }

  // The first hits of rays; `width` and `spread`: their footprint (the exact path's steps
  // and refinement follow it; 0: exact to float precision).
  std::vector<SurfaceHit> intersect(const std::vector<Ray>& rays, double width = 0, double spread = 0) {
    std::vector<SurfaceHit> out;
    if (options.exact) {
      intersectExact(rays, out, width, spread);
    } else {
      out.resize(rays.size());
      for (std::size_t i = 0; i < rays.size(); i += 16) intersectMesh16(&rays[i], std::min<std::size_t>(16, rays.size() - i), &out[i]);
    }
    return out;
  }

  // Mesh path: incoherent rays (ambient occlusion's random directions) as one Embree stream,
  // which Embree regroups itself (faster than fixed packets of random rays here).
  void occludedMeshStream(const std::vector<TraceRay>& rays, char* out) const {
    std::vector<RTCRay> stream(rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const TraceRay& q = rays[i];
      const Vec3 o = q.origin - mesh->origin;
      RTCRay& ray = stream[i];
      ray = RTCRay{};
      ray.org_x = float(o.x), ray.org_y = float(o.y), ray.org_z = float(o.z);
      ray.dir_x = float(q.dir.x), ray.dir_y = float(q.dir.y), ray.dir_z = float(q.dir.z);
      ray.tnear = 0, ray.tfar = float(q.tmax), ray.mask = ~0u;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    rtcOccluded1M(scene, &ctx, stream.data(), unsigned(stream.size()), sizeof(RTCRay));
    for (std::size_t i = 0; i < rays.size(); ++i) out[i] = stream[i].tfar < 0;
  }

  // Occlusion of secondary rays (origin, unit direction, length). The mesh path traces
  // `coherent` rays (consecutive ones about parallel and close) in packets of 16, others as a
  // stream.
  std::vector<char> occluded(const std::vector<TraceRay>& rays, bool coherent = false) {
    std::vector<char> out(rays.size(), 0);
    if (options.exact) {
      occludedExact(rays, out);
    } else if (!coherent) {
      occludedMeshStream(rays, out.data());
    } else {
      for (std::size_t i = 0; i < rays.size(); i += 16)
        occludedMesh16(&rays[i], std::min<std::size_t>(16, rays.size() - i), &out[i], true);
    }
    return out;
  }
};

Renderer::Renderer(const Tree& tree, const RenderOptions& options) : Renderer(tree, nullptr, options) {}

Renderer::Renderer(const Tree& tree, std::shared_ptr<const polygonize::Mesh> mesh, const RenderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (options.width < 1 || options.height < 1 || options.width > 16384 || options.height > 16384)
    throw Error("image size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                " is out of range (1..16384 per side)");
  if (options.supersample < 1 || options.supersample > 8) throw Error("supersampling must be 1..8 per axis");
  if (options.aoSamples < 0 || options.aoSamples > 256) throw Error("ambient-occlusion samples must be 0..256");
  if (options.bandCells < 0 || options.bandCells > 1024) throw Error("surface band cells must be 0..1024");
  auto start = std::chrono::steady_clock::now();
  Impl& m = *impl_;
  m.options = options;
  m.tree = &tree;
  m.scene = rtcNewScene(m.device.device);
  // A static scene traced many times: spend more on the BVH build for faster traversal.
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  // Robust traversal: without it rays that meet a shared triangle edge exactly can slip
  // through the mesh (background holes, dark back-face pixels, light leaks).
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  m.device.check("creating the scene");
  if (!tree.empty()) {
    m.program = Program::compile(tree);
    m.bounds = tree.worldBounds();
    m.diag = m.bounds.isEmpty() ? 1 : std::max(1e-9, blobtree::length(m.bounds.hi - m.bounds.lo));
    if (options.exact) {
      m.tracer = std::make_unique<FieldTracer>(m.program, tree, m.bounds, 1e-5 * m.diag);
      // Rays march only where the surface can be: the band's cells, a few pixels across.
      const int cells = options.bandCells > 0 ? options.bandCells : std::clamp(std::max(options.width, options.height) / 7, 24, 128);
      m.tracer->useBand(std::make_shared<view::SurfaceBand>(m.program, m.bounds, 0.5, cells));
      m.buildLeaves();
    } else {
      m.buildMesh(std::move(mesh));
    }
  }
  rtcCommitScene(m.scene);
  m.device.check("building the ray-tracing scene");
  stats_.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Renderer::~Renderer() = default;

std::size_t Renderer::triangleCount() const { return impl_->mesh->triangleCount(); }

std::optional<Pick> Renderer::trace(const Ray& ray) const {
  Impl& m = *impl_;
  if (m.tree->empty()) return std::nullopt;
  std::vector<SurfaceHit> h = m.intersect({ray});
  if (!h[0].hit) return std::nullopt;
  Pick p;
  p.hit = true;
  p.point = h[0].point;
  p.normal = blobtree::dot(h[0].normal, ray.dir) > 0 ? -h[0].normal : h[0].normal;
  p.distance = h[0].t;
  return p;
}

std::vector<char> Renderer::occluded(const std::vector<Ray>& rays, const std::vector<double>& lengths) const {
  if (rays.size() != lengths.size()) throw Error("occluded: one length per ray");
  if (impl_->tree->empty()) return std::vector<char>(rays.size(), 0);
  std::vector<TraceRay> tr(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) tr[i] = {rays[i].origin, rays[i].dir, 0, lengths[i]};
  return impl_->occluded(tr);
}

Pick Renderer::pick(const view::View& view, double px, double py) const {
  view::ViewRays rays(view);
  auto p = trace(rays.ray(px, py));
  if (!p) return {};
  // The primitive that contributes most at the hit (the one answer every picker uses).
  p->primitive = view::primitiveAt(*impl_->tree, p->point, impl_->bias());
  return *p;
}

Image Renderer::render(const view::View& view, const std::vector<Light>& lights) {
  auto start = std::chrono::steady_clock::now();
  Impl& m = *impl_;
  const RenderOptions& o = m.options;
  if (view.width < 1 || view.height < 1 || view.width > 16384 || view.height > 16384)
    throw Error("image size " + std::to_string(view.width) + "x" + std::to_string(view.height) +
                " is out of range (1..16384 per side)");
  view::ViewRays rays(view);
  Image img(view.width, view.height);
  const std::size_t pixels = std::size_t(view.width) * std::size_t(view.height);
  if (o.transparent) img.alpha.assign(pixels, 0.f);
  if (o.passes) img.depth.assign(pixels, INFINITY), img.normal.assign(3 * pixels, NAN);
  const int tile = 16, ss = o.supersample;
  const int tilesX = (view.width + tile - 1) / tile, tilesY = (view.height + tile - 1) / tile;
  const double aoRadius = o.aoRadius > 0 ? o.aoRadius : 0.15 * m.diag;
  // A sample's footprint (ViewRays::pixelFootprint over the supersampling): the exact path
  // resolves the surface to it, the secondary rays to the footprint at their hit.
  double pixelWidth, pixelSpread;
  rays.pixelFootprint(pixelWidth, pixelSpread);
  pixelWidth /= ss, pixelSpread /= ss;
  std::atomic<std::uint64_t> primary{0}, shadow{0}, ao{0};
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progressMutex;

  auto renderTile = [&](int tx, int ty) {
    const int x0 = tx * tile, y0 = ty * tile;
    const int x1 = std::min(view.width, x0 + tile), y1 = std::min(view.height, y0 + tile);
    // 1. Primary rays through the sample positions of every pixel of the tile.
    std::vector<Ray> prim;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x)
        for (int sy = 0; sy < ss; ++sy)
          for (int sx = 0; sx < ss; ++sx) prim.push_back(rays.ray(x + (sx + 0.5) / ss, y + (sy + 0.5) / ss));
    std::vector<SurfaceHit> hits =
        m.tree->empty() ? std::vector<SurfaceHit>(prim.size()) : m.intersect(prim, pixelWidth, pixelSpread);
    primary += prim.size();
    // 2. Secondary rays: shadows towards each shadowing light, ambient-occlusion samples,
    //    light by light and sample by sample over the tile's hits, so that consecutive rays
    //    start near each other (and a light's shadow rays are parallel): they are traced as
    //    packets of 16.
    std::vector<std::uint32_t> hitIndex;  // the hits of the tile, in order
    for (std::size_t i = 0; i < hits.size(); ++i) {
      SurfaceHit& h = hits[i];
      if (!h.hit) continue;
      if (blobtree::dot(h.normal, prim[i].dir) > 0) h.normal = -h.normal;  // face the viewer
      hitIndex.push_back(std::uint32_t(i));
    }
    const std::size_t nh = hitIndex.size();
    std::vector<const Light*> shadowing;
    if (o.shadows)
      for (const Light& l : lights)
        if (l.shadows) shadowing.push_back(&l);
    std::vector<TraceRay> shadowRays(shadowing.size() * nh), aoRays(std::size_t(o.aoSamples) * nh);
    for (std::size_t q = 0; q < nh; ++q) {
      const std::size_t i = hitIndex[q];
      const SurfaceHit& h = hits[i];
      const Vec3 o0 = h.point + h.normal * m.bias();
      const double footprint = pixelWidth + pixelSpread * h.t;
      // Ambient occlusion is soft: an occluder thinner than a 16th of its reach changes it
      // by less than its sampling noise, so its rays resolve no finer.
      const double aoFootprint = std::max(footprint, aoRadius / 16);
      for (std::size_t l = 0; l < shadowing.size(); ++l)
        shadowRays[l * nh + q] = {o0, blobtree::normalize(shadowing[l]->direction), 0, 4 * m.diag, footprint};
      std::uint64_t rng = splitmix64(o.seed ^ splitmix64(std::uint64_t(i) + (std::uint64_t(x0 + 7919 * y0) << 20)));
      Vec3 t, b;
      basis(h.normal, t, b);
      for (int k = 0; k < o.aoSamples; ++k) {
        // Cosine-weighted direction about the normal (Malley's method).
        double u1 = uniform(rng), u2 = uniform(rng), r = std::sqrt(u1), phi = 2 * std::numbers::pi * u2;
        Vec3 d = t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + h.normal * std::sqrt(std::max(0.0, 1 - u1));
        aoRays[std::size_t(k) * nh + q] = {o0, d, 0, aoRadius, aoFootprint};
      }
    }
    const std::vector<char> inShadow = nh ? m.occluded(shadowRays, /*coherent=*/true) : std::vector<char>();
    const std::vector<char> aoBlocked = nh ? m.occluded(aoRays) : std::vector<char>();
    // 3. Shade.
    std::vector<Vec3> colour(prim.size());
    for (std::size_t i = 0, q = 0; i < hits.size(); ++i) {
      const SurfaceHit& h = hits[i];
      if (!h.hit) {
        // Background: a vertical gradient in screen space.
        int py = y0 + int((i / std::size_t(ss * ss)) / std::size_t(x1 - x0));
        double a = double(py) / std::max(1, view.height - 1);
        colour[i] = o.backgroundTop * (1 - a) + o.backgroundBottom * a;
        continue;
      }
      const Vec3 v = -prim[i].dir;
      Vec3 c{0, 0, 0};
      for (std::size_t l = 0, sl = 0; l < lights.size(); ++l) {
        const Light& light = lights[l];
        const Vec3 ld = blobtree::normalize(light.direction);
        bool lit = true;
        if (o.shadows && light.shadows) lit = !inShadow[sl++ * nh + q];
        const double ndl = blobtree::dot(h.normal, ld);
        if (!lit || ndl <= 0) continue;
        // Lambert diffuse plus a Blinn-Phong highlight, tinted by the light.
        const Vec3 half = blobtree::normalize(ld + v);
        const double spec = 0.3 * std::pow(std::max(0.0, blobtree::dot(h.normal, half)), 48.0);
        for (int ch = 0; ch < 3; ++ch) c[ch] += light.intensity * light.color[ch] * (h.albedo[ch] * ndl + spec);
      }
      double open = 1;
      if (o.aoSamples > 0) {
        int blocked = 0;
        for (int k = 0; k < o.aoSamples; ++k) blocked += aoBlocked[std::size_t(k) * nh + q];
        open = 1 - double(blocked) / o.aoSamples;
      }
      const double ambient = 0.28 * open;
      colour[i] = c + Vec3{h.albedo.x * ambient, h.albedo.y * ambient, h.albedo.z * ambient};
      ++q;
    }
    shadow += shadowRays.size();
    ao += aoRays.size();
    // 4. Average the samples of each pixel. With a transparent background the colour is the
    //    mean of the samples that hit (straight alpha) and the alpha their fraction; the passes
    //    take the nearest sample that hit.
    std::size_t k = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        Vec3 sum{0, 0, 0}, hitSum{0, 0, 0};
        int covered = 0;
        const SurfaceHit* nearest = nullptr;
        for (int q = 0; q < ss * ss; ++q, ++k) {
          sum += colour[k];
          if (!hits[k].hit) continue;
          hitSum += colour[k], ++covered;
          if (!nearest || hits[k].t < nearest->t) nearest = &hits[k];
        }
        const std::size_t px = std::size_t(y) * std::size_t(view.width) + std::size_t(x);
        if (o.transparent) {
          img.set(x, y, covered ? hitSum / double(covered) : Vec3{0, 0, 0});
          img.alpha[px] = float(covered) / float(ss * ss);
        } else {
          img.set(x, y, sum / double(ss * ss));
        }
        if (o.passes && nearest) {
          const Vec3 d = nearest->point - rays.eye();
          img.depth[px] = float(blobtree::dot(d, rays.forward()));
          const Vec3& n = nearest->normal;
          img.normal[3 * px] = float(blobtree::dot(n, rays.right()));
          img.normal[3 * px + 1] = float(blobtree::dot(n, rays.up()));
          img.normal[3 * px + 2] = float(-blobtree::dot(n, rays.forward()));
        }
      }
    if (o.progress) {
      std::lock_guard lock(progressMutex);  // counted under the lock, so progress never goes back
      if (!o.progress(double(++done) / (tilesX * tilesY))) cancelled = true;
    }
  };

  tbb::parallel_for(tbb::blocked_range2d<int>(0, tilesY, 1, 0, tilesX, 1), [&](const tbb::blocked_range2d<int>& r) {
    for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
      for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx)
        if (!cancelled) renderTile(tx, ty);
  });
  if (cancelled) throw Error("cancelled");
  m.device.check("rendering");
  stats_.primaryRays += primary;
  stats_.shadowRays += shadow;
  stats_.aoRays += ao;
  stats_.fieldSamples = m.fieldSamples;
  stats_.renderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return img;
}

std::uint64_t Renderer::castRays(const view::View& view, const Vec3* shadowTo, std::uint64_t* shadowRays) const {
  const Impl& m = *impl_;
  if (m.options.exact) throw Error("castRays: the throughput probe is for the mesh path");
  view::ViewRays rays(view);
  std::atomic<std::uint64_t> hits{0}, shadows{0};
  const int bx = (view.width + 3) / 4, by = (view.height + 3) / 4;
  tbb::parallel_for(tbb::blocked_range<int>(0, by), [&](const tbb::blocked_range<int>& r) {
    std::uint64_t h = 0, sh = 0;
    for (int j = r.begin(); j < r.end(); ++j)
      for (int i = 0; i < bx; ++i) {
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        for (int k = 0; k < 16; ++k) {
          const int x = 4 * i + (k & 3), y = 4 * j + (k >> 2);
          valid[k] = x < view.width && y < view.height ? -1 : 0;
          Ray ray = rays.ray(x + 0.5, y + 0.5);
          setLane(rh.ray, std::size_t(k), ray.origin - m.mesh->origin, ray.dir, INFINITY);  // relative to the mesh's origin
          rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // neighbouring pixels: coherent rays
        rtcIntersect16(valid, m.scene, &ctx, &rh);
        if (!shadowTo) {
          for (int k = 0; k < 16; ++k) h += valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
          continue;
        }
        alignas(64) RTCRay16 sr;
        alignas(64) int sv[16];
        const Vec3 d = blobtree::normalize(*shadowTo);
        for (int k = 0; k < 16; ++k) {
          const bool hit = valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
          h += hit;
          sv[k] = hit ? -1 : 0;
          sh += hit;
          const float t = rh.ray.tfar[k];
          Vec3 n = blobtree::normalize(Vec3{rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]});
          if (blobtree::dot(n, Vec3{rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]}) > 0) n = -n;
          const Vec3 p = Vec3{rh.ray.org_x[k] + t * rh.ray.dir_x[k], rh.ray.org_y[k] + t * rh.ray.dir_y[k],
                              rh.ray.org_z[k] + t * rh.ray.dir_z[k]} + n * m.bias();
          setLane(sr, std::size_t(k), p, d, float(4 * m.diag));
        }
        rtcOccluded16(sv, m.scene, &ctx, &sr);
      }
    hits += h, shadows += sh;
  });
  if (shadowRays) *shadowRays = shadows;
  return hits;
}

std::pair<double, double> depthRange(const Box3& bounds, const view::View& view) {
  if (bounds.isEmpty()) return {0, 1};
  view::ViewRays rays(view);
  double lo = INFINITY, hi = -INFINITY;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p{c & 1 ? bounds.hi.x : bounds.lo.x, c & 2 ? bounds.hi.y : bounds.lo.y, c & 4 ? bounds.hi.z : bounds.lo.z};
    const double d = blobtree::dot(p - rays.eye(), rays.forward());
    lo = std::min(lo, d), hi = std::max(hi, d);
  }
  lo = std::max(lo, 0.0);
  if (!(hi > lo)) hi = lo + 1;
  return {lo, hi};
}

Image renderScene(const blobtree::Scene& scene, const RenderOptions& options, RenderStats* stats, const std::string& file) {
  std::vector<Light> lights = readLights(scene.lights, scene.camera, file);
  Renderer r(scene.tree, options);
  view::View view;
  view.width = options.width, view.height = options.height;
  view.camera = scene.camera;
  Image img = r.render(view, lights);
  if (stats) *stats = r.stats();
  return img;
}

}  // namespace blot::render
