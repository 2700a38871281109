#include "blot/npr/ink.h"

#include <chrono>

#include "blot/blobtree/error.h"

namespace blot::npr {

namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

bool pointVisible(const render::Renderer& tracer, const sketch::ViewRays& rays, const Vec3& p, double biasPx) {
  // A ray from the eye (or, orthographic, from in front of the point along the view)
  // towards the point: visible if the first hit is not before the point, less the bias.
  const bool ortho = rays.view().camera.projection == blobtree::Camera::Projection::Orthographic;
  const Vec3 dir = ortho ? rays.forward() : blobtree::normalize(p - rays.eye());
  const double back = ortho ? 2 * (1 + blobtree::length(p - rays.eye())) : 0;
  const sketch::Ray ray{ortho ? p - dir * back : rays.eye(), dir};
  const double dist = blobtree::length(p - ray.origin);
  auto h = tracer.trace(ray);
  return !h || h->distance >= dist - biasPx * rays.pixelSize(p);
}

std::vector<Stroke> visibleStrokes(const SurfaceCurve& curve, const render::Renderer& tracer, const sketch::View& view,
                                   double biasPx, const std::string& kind, double width, std::size_t* hidden) {
  const sketch::ViewRays rays(view);
  std::vector<Stroke> out;
  Stroke run;
  run.kind = kind, run.width = width;
  auto flush = [&] {
    if (run.points.size() >= 2) out.push_back(run);
    run.points.clear();
  };
  std::vector<char> vis(curve.points.size());
  for (std::size_t i = 0; i < curve.points.size(); ++i) vis[i] = pointVisible(tracer, rays, curve.points[i], biasPx);
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    if (!vis[i]) {
      if (hidden) ++*hidden;
      flush();
      continue;
    }
    run.points.push_back(rays.project(curve.points[i]));
  }
  // A closed curve that is visible all round stays closed; one whose visible run wraps past
  // the start is joined.
  if (curve.closed && out.empty() && run.points.size() == curve.points.size()) {
    run.closed = true;
    flush();
  } else {
    if (curve.closed && !out.empty() && !run.points.empty() && vis.front()) {
      run.points.insert(run.points.end(), out.front().points.begin(), out.front().points.end());
      out.erase(out.begin());
    }
    flush();
  }
  return out;
}

InkDrawing drawInk(const blobtree::Scene& scene, const InkOptions& o) {
  if (o.width < 16 || o.height < 16 || o.width > 16384 || o.height > 16384)
    throw Error("drawing size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " is out of range (16..16384 per side)");
  if (!(o.strokeWidth > 0 && o.strokeWidth <= 100)) throw Error("stroke width must be in (0, 100] pixels");
  const auto start = std::chrono::steady_clock::now();
  InkDrawing d;
  d.width = o.width, d.height = o.height;
  if (scene.tree.empty()) return d;
  sketch::View view;
  view.width = o.width, view.height = o.height;
  view.camera = scene.camera;
  // 1. The mesh that seed and visibility rays are cast against.
  auto t = std::chrono::steady_clock::now();
  render::RenderOptions ro;
  ro.width = o.width, ro.height = o.height;
  ro.meshResolution = o.meshResolution;
  render::Renderer tracer(scene.tree, ro);
  d.stats.meshSeconds = since(t);
  // 2. Particles on the surface; those nearly edge-on to the view seed silhouettes.
  Field field(scene.tree);
  std::vector<Vec3> seeds;
  std::vector<Particle> particles;
  if (o.particles > 0) {
    t = std::chrono::steady_clock::now();
    ParticleOptions po;
    po.target = o.particles;
    po.seed = o.seed;
    const sketch::ViewRays rays(view);
    const bool ortho = view.camera.projection == blobtree::Camera::Projection::Orthographic;
    particles = sampleSurface(field, po, &d.stats.particles);
    d.stats.particleCount = particles.size();
    for (const Particle& p : particles) {
      const Vec3 v = ortho ? rays.forward() : blobtree::normalize(p.position - rays.eye());
      if (std::abs(blobtree::dot(p.normal, v)) < 0.1) seeds.push_back(p.position);
    }
    d.stats.particleSeeds = seeds.size();
    d.stats.particleSeconds = since(t);
  }
  // 3. Silhouettes on the exact field.
  t = std::chrono::steady_clock::now();
  std::vector<SurfaceCurve> curves = traceSilhouettes(field, tracer, view, o.silhouettes, &d.stats.silhouettes, seeds);
  d.stats.silhouetteSeconds = since(t);
  // 4. Creases near the particles.
  std::vector<SurfaceCurve> creases;
  if (o.creases && !particles.empty()) {
    t = std::chrono::steady_clock::now();
    creases = traceCreases(field, particles, view, o.creaseOptions, &d.stats.creases);
    d.stats.creaseSeconds = since(t);
  }
  // 5. Hatching at dark particles.
  std::vector<SurfaceCurve> hatches;
  if (o.hatching && !particles.empty()) {
    t = std::chrono::steady_clock::now();
    HatchOptions ho = o.hatchOptions;
    ho.light = render::defaultLights(scene.camera).front().direction;
    ho.seed = o.seed;
    hatches = traceHatching(field, particles, view, ho, &d.stats.hatching);
    d.stats.hatchSeconds = since(t);
  }
  // 5b. Stipples at dark particles.
  std::vector<Vec3> dots;
  if (o.stipples && !particles.empty()) {
    HatchOptions so = o.hatchOptions;
    so.light = render::defaultLights(scene.camera).front().direction;
    so.seed = o.seed;
    dots = placeStipples(particles, view, so);
  }
  // 6. Hidden-line removal by ray casting, projection to the image.
  t = std::chrono::steady_clock::now();
  for (const SurfaceCurve& c : curves) {
    std::vector<Stroke> s = visibleStrokes(c, tracer, view, o.visibilityBiasPx, "silhouette", o.strokeWidth,
                                           &d.stats.hiddenPoints);
    for (Stroke& x : s) d.stats.visiblePoints += x.points.size(), d.strokes.push_back(std::move(x));
  }
  for (const SurfaceCurve& c : hatches) {
    std::vector<Stroke> s = visibleStrokes(c, tracer, view, o.visibilityBiasPx, "hatch",
                                           o.strokeWidth * o.hatchWidthFactor, &d.stats.hiddenPoints);
    for (Stroke& x : s) d.stats.visiblePoints += x.points.size(), d.strokes.push_back(std::move(x));
  }
  if (!dots.empty()) {
    // A dot is a stroke of two coincident points (a round pen's footprint), hidden like the
    // rest: its curve is the single particle position.
    const sketch::ViewRays rays(view);
    for (const Vec3& p : dots) {
      if (!pointVisible(tracer, rays, p, o.visibilityBiasPx)) {
        ++d.stats.hiddenPoints;
        continue;
      }
      const Vec2 q = rays.project(p);
      Stroke s;
      s.points = {q, q};
      s.kind = "stipple";
      s.width = o.strokeWidth * o.stippleWidthFactor;
      d.strokes.push_back(std::move(s));
      ++d.stats.stipples;
    }
  }
  for (const SurfaceCurve& c : creases) {
    std::vector<Stroke> s = visibleStrokes(c, tracer, view, o.visibilityBiasPx, "crease", o.strokeWidth,
                                           &d.stats.hiddenPoints);
    for (Stroke& x : s) d.stats.visiblePoints += x.points.size(), d.strokes.push_back(std::move(x));
  }
  orderForPlotting(d.strokes);
  d.stats.visibilitySeconds = since(t);
  d.stats.strokes = d.strokes.size();
  d.stats.totalSeconds = since(start);
  return d;
}

}  // namespace blot::npr
