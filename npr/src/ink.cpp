#include "blot/npr/ink.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "blot/blobtree/error.h"

namespace blot::npr {

namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void checkOptions(const InkOptions& o) {
  if (o.width < 16 || o.height < 16 || o.width > 16384 || o.height > 16384)
    throw Error("drawing size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " is out of range (16..16384 per side)");
  const StrokeStyle& s = o.style;
  if (!(s.width > 0 && s.width <= 100)) throw Error("stroke width must be in (0, 100] pixels");
  if (!(s.hatchWidth > 0 && s.hatchWidth <= 10)) throw Error("the hatching width must be in (0, 10] pen widths");
  if (!(s.stippleSize > 0 && s.stippleSize <= 20)) throw Error("the stipple size must be in (0, 20] pen widths");
  if (!(s.taper >= 0 && s.taper <= 0.5)) throw Error("the taper must be in [0, 0.5] of a stroke's length");
  if (!(s.taperMin > 0 && s.taperMin <= 1)) throw Error("the taper's tip width must be in (0, 1]");
  if (!(s.widthMin > 0 && s.widthMax >= s.widthMin && s.widthMax <= 20))
    throw Error("the width range must satisfy 0 < min <= max <= 20");
  if (!(o.hatchOptions.lengthPx >= 1 && o.hatchOptions.lengthPx <= 500))
    throw Error("the hatching length must be in [1, 500] pixels");
  if (!(o.hatchOptions.threshold >= 0 && o.hatchOptions.threshold <= 1))
    throw Error("the hatching threshold must be in [0, 1]");
}

}  // namespace

namespace {

// The visible runs of a curve whose points' visibility is known (vis[i] for point i).
std::vector<Stroke> strokesOf(const SurfaceCurve& curve, const char* vis, const view::ViewRays& rays,
                              const std::string& kind, double width, std::size_t* hidden,
                              const std::function<double(const Vec3&)>& widthScale) {
  std::vector<Stroke> out;
  Stroke run;
  run.kind = kind, run.width = width;
  auto flush = [&] {
    if (run.points.size() >= 2) out.push_back(run);
    run.points.clear(), run.widths.clear();
  };
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    if (!vis[i]) {
      if (hidden) ++*hidden;
      flush();
      continue;
    }
    run.points.push_back(rays.project(curve.points[i]));
    if (widthScale) run.widths.push_back(width * widthScale(curve.points[i]));
  }
  // A closed curve that is visible all round stays closed; one whose visible run wraps past
  // the start is joined.
  if (curve.closed && out.empty() && run.points.size() == curve.points.size()) {
    run.closed = true;
    flush();
  } else {
    if (curve.closed && !out.empty() && !run.points.empty() && vis[0]) {
      run.points.insert(run.points.end(), out.front().points.begin(), out.front().points.end());
      run.widths.insert(run.widths.end(), out.front().widths.begin(), out.front().widths.end());
      out.erase(out.begin());
    }
    flush();
  }
  return out;
}

}  // namespace

std::vector<Stroke> visibleStrokes(const SurfaceCurve& curve, const Visibility& visibility, const std::string& kind,
                                   double width, std::size_t* hidden,
                                   const std::function<double(const Vec3&)>& widthScale) {
  const std::vector<char> vis = visibility.visible(curve.points);
  return strokesOf(curve, vis.data(), visibility.rays(), kind, width, hidden, widthScale);
}

namespace {

// Creases traced with `options` at the view's pixel size `pixel` (at the model's centre):
// they serve views whose pixel size there is within 10 % of it.
struct CreaseSet {
  double pixel = 0;
  CreaseOptions options;
  std::vector<SurfaceCurve> curves;
  bool serves(double px, const CreaseOptions& o) const {
    return std::abs(px - pixel) <= 0.1 * pixel && o.angleDegrees == options.angleDegrees &&
           o.stepPx == options.stepPx && o.maxSteps == options.maxSteps;
  }
  // How far across a crease its points are located: a few trace steps.
  double reach() const { return 4 * options.stepPx * pixel; }
};

}  // namespace

// What a drawing keeps of its model between views (InkSession), and what it was made from.
struct InkSession::Model {
  std::shared_ptr<const void> revision;  // the tree's root's derived data
  int meshResolution = 0;
  const polygonize::Mesh* givenMesh = nullptr;
  std::size_t particleTarget = 0;
  std::uint64_t seed = 0;
  blobtree::Tree tree;  // the model's own copy, which the objects below refer to
  std::unique_ptr<render::Renderer> tracer;
  std::unique_ptr<Field> field;
  std::vector<Particle> particles;
  ParticleStats particleStats;
  std::vector<SurfaceCurve> designLines;
  double meshSeconds = 0, particleSeconds = 0;
  std::optional<CreaseSet> creases;
  CreaseStats creaseStats;
  double creaseSeconds = 0;

  bool madeFor(const blobtree::Tree& t, const InkOptions& o, const polygonize::Mesh* mesh) const {
    return revision && !t.empty() && t.node(t.root()).derived.ptr == revision && givenMesh == mesh &&
           (mesh || meshResolution == o.meshResolution) && particleTarget == o.particles && seed == o.seed;
  }
};

namespace {

// Where the field of `after` can differ from that of `before`: the world bounds, in both
// trees, of every node whose record differs (parameters, transform, children) or that only
// one of them has. A node's field outside its bounds is 0 whatever its parameters, and every
// operator combines its children point by point, so the field is the same elsewhere. Empty
// when the trees are equal; both trees' bounds when their roots differ.
Box3 changedRegion(const blobtree::Tree& before, const blobtree::Tree& after) {
  Box3 out;
  if (before.empty() || after.empty() || before.root() != after.root()) {
    if (!before.empty()) out.extend(before.worldBounds());
    if (!after.empty()) out.extend(after.worldBounds());
    return out;
  }
  for (blobtree::NodeId id : before.subtree(before.root()))
    if (!after.contains(id) || !(after.node(id) == before.node(id))) {
      out.extend(before.worldBounds(id));
      if (after.contains(id)) out.extend(after.worldBounds(id));
    }
  for (blobtree::NodeId id : after.subtree(after.root()))
    if (!before.contains(id)) out.extend(after.worldBounds(id));
  return out;
}

}  // namespace

InkSession::InkSession() = default;
InkSession::~InkSession() = default;

InkDrawing drawInk(const blobtree::Scene& scene, const InkOptions& o) { return InkSession().draw(scene, o); }

InkDrawing InkSession::draw(const blobtree::Scene& scene, const InkOptions& o, std::shared_ptr<const polygonize::Mesh> mesh) {
  checkOptions(o);
  const auto start = std::chrono::steady_clock::now();
  auto progress = [&](const char* stage, double f) {
    if (o.progress) o.progress(stage, f);
  };
  InkDrawing d;
  d.width = o.width, d.height = o.height;
  keptModel_ = keptCreases_ = false;
  if (scene.tree.empty()) return d;
  view::View view;
  view.width = o.width, view.height = o.height;
  view.camera = scene.camera;
  const view::ViewRays rays(view);
  const Vec3 light = render::defaultLights(scene.camera).front().direction;
  auto t = std::chrono::steady_clock::now();
  // 1. The model's stages, kept when the tree and their options are the same: the mesh that
  //    seed and visibility rays are cast against, the field, the surface particles (whose
  //    relaxation does not depend on the view) and the reliefs' design lines.
  keptModel_ = model_ && model_->madeFor(scene.tree, o, mesh.get());
  // After an edit (or with only the mesh or the mesh resolution changed), the particles and
  // creases away from what changed are still on the surface: they are carried into the new
  // model, and only the rest is made again (when the change is a small part of the model; a
  // large one is drawn afresh).
  std::optional<CreaseSet> carried;  // the creases away from the change
  std::vector<Particle> carriedParticles;
  double carriedSigma = 0;
  Box3 changed;
  if (!keptModel_ && model_) {
    changed = changedRegion(model_->tree, scene.tree);
    const Box3 all = scene.tree.worldBounds();
    auto volume = [](const Box3& b) { return b.isEmpty() ? 0.0 : b.size().x * b.size().y * b.size().z; };
    const bool small = volume(changed.intersected(all)) < 0.25 * volume(all);
    if (small && model_->particleTarget == o.particles && model_->seed == o.seed && model_->particleStats.sigmaHat > 0)
      carriedParticles = std::move(model_->particles), carriedSigma = model_->particleStats.sigmaHat;
    // The creases were found from the particles: they are carried with them only.
    if (carriedSigma > 0 && model_->creases) {
      carried.emplace(*model_->creases);
      const Box3 near = changed.grown(carried->reach());
      std::erase_if(carried->curves, [&](const SurfaceCurve& c) {
        return std::any_of(c.points.begin(), c.points.end(), [&](const Vec3& p) { return near.contains(p); });
      });
    }
  }
  if (!keptModel_) {
    model_.reset();  // its objects refer to its tree: drop them together
    auto m = std::make_unique<Model>();
    m->revision = scene.tree.node(scene.tree.root()).derived.ptr;
    m->meshResolution = o.meshResolution, m->givenMesh = mesh.get();
    m->particleTarget = o.particles, m->seed = o.seed;
    m->tree = scene.tree;
    progress("mesh", 0);
    render::RenderOptions ro;
    ro.width = o.width, ro.height = o.height;
    ro.meshResolution = o.meshResolution;
    m->tracer = std::make_unique<render::Renderer>(m->tree, std::move(mesh), ro);
    m->meshSeconds = since(t);
    progress("particles", 0.1);
    m->field = std::make_unique<Field>(m->tree);
    if (o.particles > 0) {
      t = std::chrono::steady_clock::now();
      ParticleOptions po;
      po.target = o.particles;
      po.seed = o.seed;
      if (carriedSigma > 0) {
        m->particles = resampleSurface(*m->field, carriedParticles, changed, carriedSigma, po, &m->particleStats);
        m->particleStats.sigmaHat = carriedSigma;
      } else {
        m->particles = sampleSurface(*m->field, po, &m->particleStats);
      }
      m->particleSeconds = since(t);
    }
    m->designLines = reliefDesignLines(m->tree);
    model_ = std::move(m);
  }
  Model& m = *model_;
  const render::Renderer& tracer = *m.tracer;
  const Field& field = *m.field;
  const std::vector<Particle>& particles = m.particles;
  d.stats.meshSeconds = keptModel_ ? 0 : m.meshSeconds;
  d.stats.particles = m.particleStats;
  d.stats.particleCount = particles.size();
  d.stats.particleSeconds = keptModel_ ? 0 : m.particleSeconds;
  // 2. The particles nearly edge-on to the view seed silhouettes.
  std::vector<Vec3> seeds;
  if (!particles.empty()) {
    const bool ortho = view.camera.projection == blobtree::Camera::Projection::Orthographic;
    for (const Particle& p : particles) {
      const Vec3 v = ortho ? rays.forward() : blobtree::normalize(p.position - rays.eye());
      if (std::abs(blobtree::dot(p.normal, v)) < 0.1) seeds.push_back(p.position);
    }
    d.stats.particleSeeds = seeds.size();
  }
  // 3. Silhouettes on the exact field.
  progress("silhouettes", 0.45);
  t = std::chrono::steady_clock::now();
  std::vector<SurfaceCurve> curves = traceSilhouettes(field, tracer, view, o.silhouettes, &d.stats.silhouettes, seeds);
  d.stats.silhouetteSeconds = since(t);
  // 4. Creases near the particles, kept while the view's pixel size at the model (their
  //    trace step) stays within 10 %.
  progress("creases", 0.6);
  static const std::vector<SurfaceCurve> kNone;
  if (o.creases && !particles.empty()) {
    const double px = rays.pixelSize(field.bounds().center());
    const CreaseOptions& co = o.creaseOptions;
    keptCreases_ = m.creases && m.creases->serves(px, co);
    if (!keptCreases_) {
      t = std::chrono::steady_clock::now();
      m.creaseStats = {};
      CreaseSet traced{px, co, {}};
      if (carried && carried->serves(px, co)) {
        // With creases carried, only where they were dropped is searched again: the changed
        // region and the trace reach around it, grown by the reach of a particle's probes
        // (1.5 sigma, for the largest sigma), so that every dropped crease has particles there.
        double sMax = 0;
        for (const Particle& p : particles) sMax = std::max(sMax, p.sigma);
        const Box3 searchIn = changed.grown(carried->reach() + 3 * sMax);
        traced.curves = traceCreases(field, particles, view, co, &m.creaseStats, carried->curves, &searchIn);
      } else {
        traced.curves = traceCreases(field, particles, view, co, &m.creaseStats);
      }
      m.creases = std::move(traced);
      m.creaseSeconds = since(t);
    }
    d.stats.creases = m.creaseStats;
    d.stats.creaseSeconds = keptCreases_ ? 0 : m.creaseSeconds;
  }
  const std::vector<SurfaceCurve>& creases = o.creases && !particles.empty() ? m.creases->curves : kNone;
  // ... and the reliefs' design lines (feature lines, hard bumps' rims), which are creases
  // by the person's intent.
  const std::vector<SurfaceCurve>& designLines = o.creases ? m.designLines : kNone;
  // 5. Interior strokes and stipples at the particles the measure picks.
  progress("hatching", 0.7);
  HatchOptions ho = o.hatchOptions;
  ho.light = light;
  ho.seed = o.seed;
  std::vector<SurfaceCurve> hatches;
  if (o.hatching && !particles.empty()) {
    t = std::chrono::steady_clock::now();
    hatches = traceHatching(field, particles, view, ho, &d.stats.hatching);
    d.stats.hatchSeconds = since(t);
  }
  std::vector<Vec3> dots;
  if (o.stipples && !particles.empty()) dots = placeStipples(field, particles, view, ho);
  // 6. Hidden-line removal, stylisation (width by depth or tone, tapered ends), projection.
  progress("hidden lines", 0.8);
  t = std::chrono::steady_clock::now();
  const Visibility visibility(m.tree, view, &tracer, particles, o.visibility);
  const StrokeStyle& st = o.style;
  std::function<double(const Vec3&)> widthScale;
  if (st.widthBy == WidthBy::Depth) {
    // Near the front of the scene's bounding sphere widthMax, at its back widthMin.
    const Box3& b = field.bounds();
    const Vec3 c = (b.lo + b.hi) * 0.5;
    const double R = 0.5 * blobtree::length(b.hi - b.lo), dc = blobtree::dot(c - rays.eye(), rays.forward());
    widthScale = [&rays, &st, R, dc](const Vec3& p) {
      const double u = std::clamp((blobtree::dot(p - rays.eye(), rays.forward()) - (dc - R)) / (2 * R), 0.0, 1.0);
      return st.widthMax + (st.widthMin - st.widthMax) * u;
    };
  } else if (st.widthBy == WidthBy::Tone) {
    widthScale = [&field, &st, light](const Vec3& p) {
      Vec3 g;
      field.valueAndGradient(p, g);
      const double gl = blobtree::length(g);
      const double tone = gl > 0 ? 1 - std::max(0.0, -blobtree::dot(g, light) / gl) : 0.5;
      return st.widthMin + (st.widthMax - st.widthMin) * tone;
    };
  }
  // Every curve point and dot in one batch (the exact field's tracer is fast in batches).
  struct Group {
    const std::vector<SurfaceCurve>* curves;
    const char* kind;
    double width;
  };
  const Group groups[] = {{&curves, "silhouette", st.width}, {&hatches, "hatch", st.width * st.hatchWidth},
                          {&creases, "crease", st.width}, {&designLines, "feature", st.width}};
  std::vector<Vec3> all;
  for (const Group& g : groups)
    for (const SurfaceCurve& c : *g.curves) all.insert(all.end(), c.points.begin(), c.points.end());
  all.insert(all.end(), dots.begin(), dots.end());
  const std::vector<char> vis = visibility.visible(all);
  std::size_t at = 0;
  for (const Group& g : groups)
    for (const SurfaceCurve& c : *g.curves) {
      for (Stroke& x : strokesOf(c, &vis[at], rays, g.kind, g.width, &d.stats.hiddenPoints, widthScale)) {
        taper(x, st.taper, st.taperMin);
        d.stats.visiblePoints += x.points.size();
        d.strokes.push_back(std::move(x));
      }
      at += c.points.size();
    }
  // A dot is a stroke of two coincident points (a round pen's footprint).
  for (const Vec3& p : dots) {
    if (!vis[at++]) {
      ++d.stats.hiddenPoints;
      continue;
    }
    const Vec2 q = rays.project(p);
    Stroke s;
    s.points = {q, q};
    s.kind = "stipple";
    s.width = st.width * st.stippleSize * (widthScale ? widthScale(p) : 1.0);
    d.strokes.push_back(std::move(s));
    ++d.stats.stipples;
  }
  // Strokes wholly outside the picture (a model beside the view) are no part of the drawing.
  std::erase_if(d.strokes, [&](const Stroke& s) {
    double lox = 1e300, loy = 1e300, hix = -1e300, hiy = -1e300;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const double r = 0.5 * s.widthAt(i);
      lox = std::min(lox, s.points[i].x - r), hix = std::max(hix, s.points[i].x + r);
      loy = std::min(loy, s.points[i].y - r), hiy = std::max(hiy, s.points[i].y + r);
    }
    return hix < 0 || hiy < 0 || lox > double(d.width) || loy > double(d.height);
  });
  orderForPlotting(d.strokes);
  d.stats.visibilitySeconds = since(t);
  d.stats.strokes = d.strokes.size();
  d.stats.totalSeconds = since(start);
  progress("done", 1);
  return d;
}

}  // namespace blot::npr
