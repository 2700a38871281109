#include "blot/npr/visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>

#include "blot/blobtree/error.h"

namespace blot::npr {

using blobtree::Vec2;

std::string toString(HiddenLineMethod m) {
  switch (m) {
    case HiddenLineMethod::RayMesh: return "mesh";
    case HiddenLineMethod::RayField: return "field";
    case HiddenLineMethod::Surfels: return "surfels";
  }
  return "mesh";
}

HiddenLineMethod parseHiddenLineMethod(const std::string& s) {
  if (s == "mesh") return HiddenLineMethod::RayMesh;
  if (s == "field") return HiddenLineMethod::RayField;
  if (s == "surfels") return HiddenLineMethod::Surfels;
  throw Error("unknown hidden-line method \"" + s + "\" (expected \"mesh\", \"field\" or \"surfels\")");
}

Visibility::Visibility(const blobtree::Tree& tree, const view::View& view, const render::Renderer* meshTracer,
                       const std::vector<Particle>& particles, const VisibilityOptions& o)
    : rays_(view), options_(o), mesh_(meshTracer) {
  if (!(o.biasPx >= 0 && o.biasPx <= 100)) throw Error("the hidden-line bias must be in [0, 100] pixels");
  switch (o.method) {
    case HiddenLineMethod::RayMesh:
      if (!mesh_) throw Error("mesh hidden-line removal needs a mesh renderer");
      break;
    case HiddenLineMethod::RayField: {
      render::RenderOptions ro;
      ro.width = view.width, ro.height = view.height;
      ro.exact = true;
      // A coarse surface band: hidden-line rays are few, so its build must stay cheap.
      ro.bandCells = 32;
      exact_ = std::make_unique<render::Renderer>(tree, ro);
      break;
    }
    case HiddenLineMethod::Surfels: {
      if (particles.empty()) throw Error("surfel hidden-line removal needs particles (--particles > 0)");
      if (!(o.surfelRadius > 0 && o.surfelRadius <= 10)) throw Error("the surfel radius must be in (0, 10] sigma");
      width_ = view.width, height_ = view.height;
      const std::size_t n = std::size_t(width_) * std::size_t(height_);
      depth_.assign(n, std::numeric_limits<float>::infinity());
      bias_.assign(n, 0.f);
      // Splat each particle as a disc tangent to the surface: for the pixels of the disc's
      // screen box, intersect the pixel's ray with the disc's plane and keep the nearest
      // depth where the hit lies within the disc.
      for (const Particle& s : particles) {
        const double r = o.surfelRadius * s.sigma;
        if (!(r > 0)) continue;
        const Vec2 c = rays_.project(s.position);
        if (!std::isfinite(c.x) || !std::isfinite(c.y)) continue;
        const double rpx = r / rays_.pixelSize(s.position) + 1;
        const int x0 = std::max(0, int(std::floor(c.x - rpx))), x1 = std::min(width_ - 1, int(std::ceil(c.x + rpx)));
        const int y0 = std::max(0, int(std::floor(c.y - rpx))), y1 = std::min(height_ - 1, int(std::ceil(c.y + rpx)));
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            const view::Ray ray = rays_.ray(x + 0.5, y + 0.5);
            const double dn = blobtree::dot(ray.dir, s.normal);
            if (std::abs(dn) < 1e-3) continue;  // edge-on: the disc covers no area here
            const double t = blobtree::dot(s.position - ray.origin, s.normal) / dn;
            const Vec3 q = ray.origin + ray.dir * t;
            if (t < 0 || blobtree::length(q - s.position) > r) continue;
            const std::size_t i = std::size_t(y) * std::size_t(width_) + std::size_t(x);
            const float d = float(depth(q));
            if (d < depth_[i]) depth_[i] = d, bias_[i] = float(r);
          }
      }
      break;
    }
  }
}

Visibility::~Visibility() = default;

double Visibility::depth(const Vec3& p) const { return blobtree::dot(p - rays_.eye(), rays_.forward()); }

bool Visibility::visible(const Vec3& p) const {
  char v = 1;
  switch (options_.method) {
    case HiddenLineMethod::RayMesh: rayVisible(*mesh_, &p, 1, &v); break;
    case HiddenLineMethod::RayField: rayVisible(*exact_, &p, 1, &v); break;
    case HiddenLineMethod::Surfels: v = surfelVisible(p); break;
  }
  return v;
}

std::vector<char> Visibility::visible(const std::vector<Vec3>& points) const {
  std::vector<char> out(points.size(), 1);
  const std::size_t grain = options_.method == HiddenLineMethod::RayField ? 256 : 64;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), grain), [&](const auto& r) {
    const std::size_t n = r.end() - r.begin();
    switch (options_.method) {
      case HiddenLineMethod::RayMesh: rayVisible(*mesh_, &points[r.begin()], n, &out[r.begin()]); break;
      case HiddenLineMethod::RayField: rayVisible(*exact_, &points[r.begin()], n, &out[r.begin()]); break;
      case HiddenLineMethod::Surfels:
        for (std::size_t i = r.begin(); i != r.end(); ++i) out[i] = surfelVisible(points[i]);
        break;
    }
  });
  // A point behind a perspective eye would project through it, mirrored onto the picture:
  // it is not seen.
  if (rays_.view().camera.projection == blobtree::Camera::Projection::Perspective)
    for (std::size_t i = 0; i < points.size(); ++i)
      if (!(blobtree::dot(points[i] - rays_.eye(), rays_.forward()) > 0)) out[i] = 0;
  return out;
}

view::Ray Visibility::rayTo(const Vec3& p, double& length) const {
  const bool ortho = rays_.view().camera.projection == blobtree::Camera::Projection::Orthographic;
  const Vec3 dir = ortho ? rays_.forward() : blobtree::normalize(p - rays_.eye());
  const double back = ortho ? 2 * (1 + blobtree::length(p - rays_.eye())) : 0;
  const view::Ray ray{ortho ? p - dir * back : rays_.eye(), dir};
  length = blobtree::length(p - ray.origin) - options_.biasPx * rays_.pixelSize(p);
  return ray;
}

void Visibility::rayVisible(const render::Renderer& tracer, const Vec3* p, std::size_t n, char* out) const {
  // Visible when nothing lies between the eye and the point moved the bias towards the eye.
  std::vector<view::Ray> rays(n);
  std::vector<double> lengths(n);
  for (std::size_t i = 0; i < n; ++i) rays[i] = rayTo(p[i], lengths[i]);
  std::vector<char> hit = tracer.occluded(rays, lengths);
  for (std::size_t i = 0; i < n; ++i) out[i] = lengths[i] <= 0 || !hit[i];
}

bool Visibility::surfelVisible(const Vec3& p) const {
  // The point is hidden only if it lies behind the discs at its pixel and at each of the 8
  // neighbours: the buffer holds depths at pixel centres, up to 0.7 px from the point, and
  // next to an outline the surface there is far in front of the outline itself. Lines within
  // a pixel of an occluder's edge therefore show (the method's resolution).
  const Vec2 q = rays_.project(p);
  const int x = int(std::floor(q.x)), y = int(std::floor(q.y));
  const double d = depth(p) - options_.biasPx * rays_.pixelSize(p);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int u = x + dx, v = y + dy;
      if (!(u >= 0 && v >= 0 && u < width_ && v < height_)) return true;  // off the image: nothing covers it
      const std::size_t i = std::size_t(v) * std::size_t(width_) + std::size_t(u);
      if (d <= double(depth_[i]) + double(bias_[i])) return true;
    }
  return false;
}

double Visibility::surfelCoverage() const {
  if (depth_.empty()) return 0;
  std::size_t n = 0;
  for (float d : depth_) n += std::isfinite(d);
  return double(n) / double(depth_.size());
}

}  // namespace blot::npr
