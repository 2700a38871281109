#include "blot/npr/particles.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>

#include "blot/blobtree/error.h"

namespace blot::npr {

namespace {

using blobtree::cross;
using blobtree::dot;
using blobtree::length;
using blobtree::normalize;

constexpr double kPi = std::numbers::pi;
// Witkin-Heckbert constants (Wickbert's values, ALGORITHMS.md §4.1).
constexpr double kAlpha = 6;                  // energy scale
constexpr double kEnergyTarget = 0.8 * kAlpha;  // E hat
constexpr double kPhi = 15;                   // surface attraction
constexpr double kRho = 15;                   // energy feedback
constexpr double kBeta = 10;                  // radius-change damping (in units of 1 / sigmaHat)
constexpr double kGamma = 4;                  // equilibrium speed (in units of sigma)
constexpr double kNu = 0.2;                   // fission energy fraction
constexpr double kDelta = 0.7;                // width of the stable radius band
constexpr double kNearSurface = 0.1;          // |F| below which particles may split or die
constexpr double kDt = 1 / kPhi;              // time step
constexpr double kMaxMove = 0.5;              // largest move per step, in units of sigma_i

// Random-number stream tags.
constexpr std::uint64_t kTagLine = 1, kTagSpawn = 2, kTagFate = 3;

constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// A counter-based stream: splitmix64 started from a hash of (seed, tag, id, step).
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t tag, std::uint64_t id, std::uint64_t step) {
    s_ = mix64(mix64(mix64(mix64(seed + 0x9e3779b97f4a7c15ull) ^ tag) ^ id) ^ step);
  }
  std::uint64_t next() {
    s_ += 0x9e3779b97f4a7c15ull;
    return mix64(s_);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  std::uint64_t s_ = 0;
};

Vec3 unitVector(Rng& r) {
  const double z = 2 * r.uniform() - 1, a = 2 * kPi * r.uniform();
  const double s = std::sqrt(std::max(0.0, 1 - z * z));
  return {s * std::cos(a), s * std::sin(a), z};
}

// Tangent frame of a normal (any unit vector).
void frame(const Vec3& n, Vec3& e1, Vec3& e2) { blobtree::orthonormalFrame(n, e1, e2); }

// The crossings of one random line with the surface.
struct LineResult {
  std::size_t crossings = 0;  // sign changes (for the area)
  std::vector<Vec3> hits;     // those refined onto the surface
};

class LineCaster {
 public:
  // Lines through the field's bounding sphere, or through that of `region` (clipped to the
  // field's bounds), sampled at the same step.
  LineCaster(const Field& field, std::uint64_t seed, const Box3* region = nullptr) : field_(field), seed_(seed) {
    const Box3 b = region ? region->intersected(field.bounds()) : field.bounds();
    center_ = b.center();
    radius_ = 0.5 * length(b.hi - b.lo) * 1.001 + 1e-12;
    box_ = b.grown(1e-6 * field.size());
    step_ = field.size() / kRaySteps;
  }
  // Crofton's formula: the area of the surface inside the sphere that `crossings` crossings
  // of `lines` uniform random lines through it imply.
  double area(std::size_t crossings, std::size_t lines) const {
    return double(crossings) * 2 * kPi * radius_ * radius_ / double(lines);
  }
  // Lines first .. first + round.size() - 1, cast in parallel into round.
  void castRound(std::size_t first, std::vector<LineResult>& round) const {
    tbb::parallel_for(std::size_t(0), round.size(), [&](std::size_t k) { round[k] = cast(first + k); });
  }
  double step() const { return step_; }

  LineResult cast(std::uint64_t index) const {
    LineResult res;
    Rng rng(seed_, kTagLine, index, 0);
    const Vec3 dir = unitVector(rng);
    Vec3 e1, e2;
    frame(dir, e1, e2);
    const double r = radius_ * std::sqrt(rng.uniform()), a = 2 * kPi * rng.uniform();
    const Vec3 origin = center_ + e1 * (r * std::cos(a)) + e2 * (r * std::sin(a)) - dir * radius_;
    double t0 = 0, t1 = 2 * radius_;
    if (!blobtree::clipRayToBox(origin, dir, box_, t0, t1) || !(t0 < t1)) return res;
    const std::size_t n = std::size_t(std::ceil((t1 - t0) / step_)) + 1;
    const double dt = (t1 - t0) / double(n - 1);
    Scratch& s = scratch_.local();
    s.x.resize(n), s.y.resize(n), s.z.resize(n), s.v.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 p = origin + dir * (t0 + dt * double(i));
      s.x[i] = float(p.x), s.y[i] = float(p.y), s.z[i] = float(p.z);
    }
    // Fixed chunks, so the values never depend on the thread count.
    for (std::size_t i = 0; i < n; i += blobtree::kBatchSize) {
      const std::size_t m = std::min(blobtree::kBatchSize, n - i);
      field_.program().evaluate({s.x.data() + i, s.y.data() + i, s.z.data() + i, m}, {s.v.data() + i}, s.ws);
    }
    for (std::size_t i = 1; i < n; ++i) {
      const double va = double(s.v[i - 1]) - Field::kIso, vb = double(s.v[i]) - Field::kIso;
      if ((va >= 0) == (vb >= 0)) continue;
      ++res.crossings;
      const double w = va / (va - vb);
      const Vec3 p = origin + dir * (t0 + dt * (double(i - 1) + w));
      Vec3 q = p;
      if (projectToSurface(field_, q, 1e-10 * field_.size(), 20) && length(q - p) < 2 * step_)
        res.hits.push_back(q);
    }
    return res;
  }

 private:
  struct Scratch {
    std::vector<float> x, y, z, v;
    blobtree::Workspace ws;
  };
  const Field& field_;
  std::uint64_t seed_;
  Vec3 center_;
  double radius_ = 1, step_ = 1;
  Box3 box_;
  mutable tbb::enumerable_thread_specific<Scratch> scratch_;
};

// Hash-grid cell keys: 21 bits per axis.
constexpr std::uint64_t kCellBits = 21, kCellMask = (1ull << kCellBits) - 1;
std::uint64_t packCell(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
  return (x << (2 * kCellBits)) | (y << kCellBits) | z;
}

// The particles being relaxed; fixed ones (kept from an earlier sampling, beside a changed
// region) repel the others but neither move nor change, split or die.
struct State {
  std::vector<Vec3> x;
  std::vector<double> sigma;
  std::vector<std::uint64_t> id;
  std::vector<char> fixed;
  std::size_t size() const { return x.size(); }
  void push(const Vec3& p, double s, std::uint64_t i, bool f = false) {
    x.push_back(p), sigma.push_back(s), id.push_back(i), fixed.push_back(f);
  }
};

// The relaxation's constants for one desired radius.
struct Relaxation {
  double sigmaHat = 0, sigmaSplit = 0, sigmaDie = 0, sigmaMax = 0, sigmaMin = 0, minGrad2 = 0;
  std::size_t cap = 0;
  std::uint64_t seed = 1;
  int iterations = 0;
  Relaxation(double sHat, std::size_t count, double size, std::uint64_t sd, int its)
      : sigmaHat(sHat), sigmaSplit(sHat / std::sqrt(kDelta)), sigmaDie(sHat * std::sqrt(kDelta)),
        sigmaMax(1.5 * sigmaSplit), sigmaMin(1e-3 * sHat), minGrad2((1e-2 / size) * (1e-2 / size)),
        cap(2 * count), seed(sd), iterations(its) {}
};

void relax(const Field& field, State& s, const Relaxation& rx, std::uint64_t& nextId, ParticleStats& st);

// Step 4: every free particle projected onto the surface by Newton steps in double, with its
// outward normal; those whose projection fails are dropped.
std::vector<Particle> finish(const Field& field, const State& s);

}  // namespace

double particleCountFor(double area, double sigma) {
  const double d = kHexSpacing * sigma;
  return 2 * area / (std::sqrt(3.0) * d * d);
}

double sigmaFor(double area, double n) { return std::sqrt(2 * area / (std::sqrt(3.0) * n)) / kHexSpacing; }

namespace {

void relax(const Field& field, State& s, const Relaxation& rx, std::uint64_t& nextId, ParticleStats& st) {
  const int fateFrom = 4, fateTo = int(0.8 * rx.iterations);
  const double sigmaHat = rx.sigmaHat, sigmaSplit = rx.sigmaSplit, sigmaDie = rx.sigmaDie, sigmaMax = rx.sigmaMax,
               sigmaMin = rx.sigmaMin, minGrad2 = rx.minGrad2;
  const std::size_t cap = rx.cap;
  std::vector<double> F, D, S, speed;
  std::vector<Vec3> grad, u;
  std::vector<float> fx, fy, fz, fv, gx, gy, gz;
  tbb::enumerable_thread_specific<blobtree::Workspace> workspaces;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> order;  // (cell key, id) -> sorted
  std::vector<std::uint32_t> index, free;
  std::vector<std::uint64_t> cellKey;
  std::vector<std::uint32_t> cellStart;
  const Vec3 gridOrigin = field.bounds().lo;
  for (int it = 0; it < rx.iterations; ++it) {
    const std::size_t n = s.size();
    // Hash grid: sort the particles by (cell, id).
    const double sMax = *std::max_element(s.sigma.begin(), s.sigma.end());
    const double cell = 3 * sMax, inv = 1 / cell;
    auto coord = [&](double v, double o) {
      const double c = std::floor((v - o) * inv) + 1;
      return std::uint64_t(std::clamp(c, 0.0, double(kCellMask)));
    };
    order.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& p = s.x[i];
      order[i] = {packCell(coord(p.x, gridOrigin.x), coord(p.y, gridOrigin.y), coord(p.z, gridOrigin.z)), i};
    }
    std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
      return a.first != b.first ? a.first < b.first : s.id[a.second] < s.id[b.second];
    });
    {
      State t;
      t.x.reserve(n), t.sigma.reserve(n), t.id.reserve(n), t.fixed.reserve(n);
      for (const auto& o : order) t.push(s.x[o.second], s.sigma[o.second], s.id[o.second], s.fixed[o.second]);
      s = std::move(t);
    }
    cellKey.clear(), cellStart.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (i == 0 || order[i].first != order[i - 1].first)
        cellKey.push_back(order[i].first), cellStart.push_back(std::uint32_t(i));
    cellStart.push_back(std::uint32_t(n));

    F.resize(n), D.resize(n), S.resize(n), speed.resize(n), grad.resize(n), u.resize(n);
    // Values and gradients from the compiled program (float) in fixed chunks of the sorted
    // order: spatially coherent batches, and the same batches whatever the thread count.
    // Only the free particles are evaluated (fixed ones keep their place).
    free.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (!s.fixed[i]) free.push_back(std::uint32_t(i));
    const std::size_t nf = free.size();
    fx.resize(nf), fy.resize(nf), fz.resize(nf), fv.resize(nf), gx.resize(nf), gy.resize(nf), gz.resize(nf);
    for (std::size_t k = 0; k < nf; ++k) {
      const Vec3& p = s.x[free[k]];
      fx[k] = float(p.x), fy[k] = float(p.y), fz[k] = float(p.z);
    }
    const std::size_t chunks = (nf + blobtree::kBatchSize - 1) / blobtree::kBatchSize;
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t k) {
      const std::size_t b = k * blobtree::kBatchSize, m = std::min(blobtree::kBatchSize, nf - b);
      field.program().evaluate({fx.data() + b, fy.data() + b, fz.data() + b, m},
                               {fv.data() + b, gx.data() + b, gy.data() + b, gz.data() + b}, workspaces.local());
    });
    for (std::size_t i = 0; i < n; ++i) F[i] = 0, grad[i] = {0, 0, 0};
    for (std::size_t k = 0; k < nf; ++k) F[free[k]] = double(fv[k]) - Field::kIso, grad[free[k]] = {gx[k], gy[k], gz[k]};

    // Repulsion and energies, gathered per particle over the 27 neighbouring cells.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cellKey.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
      std::pair<std::uint32_t, std::uint32_t> ranges[27];
      for (std::size_t c = r.begin(); c != r.end(); ++c) {
        const std::uint64_t key = cellKey[c];
        const std::uint64_t cx = key >> (2 * kCellBits), cy = (key >> kCellBits) & kCellMask, cz = key & kCellMask;
        int nr = 0;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
              if ((cx == 0 && dx < 0) || (cy == 0 && dy < 0) || (cz == 0 && dz < 0)) continue;
              if ((cx == kCellMask && dx > 0) || (cy == kCellMask && dy > 0) || (cz == kCellMask && dz > 0)) continue;
              const std::uint64_t k = packCell(std::uint64_t(std::int64_t(cx) + dx), std::uint64_t(std::int64_t(cy) + dy),
                                               std::uint64_t(std::int64_t(cz) + dz));
              auto itc = std::lower_bound(cellKey.begin(), cellKey.end(), k);
              if (itc == cellKey.end() || *itc != k) continue;
              const std::size_t ci = std::size_t(itc - cellKey.begin());
              ranges[nr++] = {cellStart[ci], cellStart[ci + 1]};
            }
        for (std::uint32_t i = cellStart[c]; i < cellStart[c + 1]; ++i) {
          if (s.fixed[i]) continue;
          const Vec3 xi = s.x[i];
          const double si = s.sigma[i], si2 = si * si, cut2i = 9 * si2;
          Vec3 ui{0, 0, 0};
          double Di = 0, Si = 0;
          for (int q = 0; q < nr; ++q)
            for (std::uint32_t j = ranges[q].first; j < ranges[q].second; ++j) {
              if (j == i) continue;
              const Vec3 rij = xi - s.x[j];
              const double r2 = dot(rij, rij);
              if (r2 < cut2i) {
                const double E = kAlpha * std::exp(-r2 / (2 * si2)) * (1 - r2 / cut2i);
                Di += E;
                Si += r2 * E;
                ui += rij * E;
              }
              const double sj = s.sigma[j], sj2 = sj * sj, cut2j = 9 * sj2;
              if (r2 < cut2j) {
                const double E = kAlpha * std::exp(-r2 / (2 * sj2)) * (1 - r2 / cut2j);
                ui += rij * (E * si2 / sj2);
              }
            }
          u[i] = ui, D[i] = Di, S[i] = Si / (si2 * si);
        }
      }
    });

    // Constraint velocity, move, radius adaptation.
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
      if (s.fixed[i]) return;
      const Vec3& g = grad[i];
      const double g2 = dot(g, g);
      Vec3 v = u[i];
      if (g2 > minGrad2) v -= g * ((dot(g, u[i]) + kPhi * F[i]) / g2);
      const double vn = length(v), si = s.sigma[i];
      speed[i] = vn;
      const double h = vn * kDt > kMaxMove * si ? kMaxMove * si / vn : kDt;
      s.x[i] += v * h;
      const double dD = -kRho * (D[i] - kEnergyTarget);
      const double dSigma = dD / (S[i] + kBeta / sigmaHat);
      const double ns = std::abs(si + dSigma * kDt);
      s.sigma[i] = std::clamp(ns, std::max(sigmaMin, 0.5 * si), std::min(sigmaMax, 2 * si));
    });

    // Fission and death, in a fixed order.
    if (it >= fateFrom && it < fateTo) {
      State t;
      t.x.reserve(n + n / 4), t.sigma.reserve(n + n / 4), t.id.reserve(n + n / 4), t.fixed.reserve(n + n / 4);
      std::size_t population = n;
      for (std::size_t i = 0; i < n; ++i) {
        const double si = s.sigma[i];
        if (s.fixed[i]) {
          t.push(s.x[i], si, s.id[i], true);
          continue;
        }
        if (std::abs(F[i]) < kNearSurface && speed[i] < kGamma * si) {
          Rng rng(rx.seed, kTagFate, s.id[i], std::uint64_t(it));
          const bool split = si > sigmaMax || (D[i] > kNu * kEnergyTarget && si > sigmaSplit);
          if (split && population < cap && dot(grad[i], grad[i]) > minGrad2) {
            Vec3 e1, e2;
            frame(normalize(grad[i]), e1, e2);
            const double a = (rng.uniform() - 0.5) * si, b = (rng.uniform() - 0.5) * si;
            const double sc = si / std::sqrt(2.0);
            t.push(s.x[i], sc, s.id[i]);
            t.push(s.x[i] + e1 * a + e2 * b, sc, nextId++);
            ++population, ++st.fissions;
            continue;
          }
          if (!split && si < sigmaDie && rng.uniform() > si / sigmaDie && population > 1) {
            --population, ++st.deaths;
            continue;
          }
        }
        t.push(s.x[i], si, s.id[i]);
      }
      s = std::move(t);
    }
    ++st.iterations;
  }
}

std::vector<Particle> finish(const Field& field, const State& s) {
  const double size = field.size();
  std::vector<std::optional<Particle>> outOpt(s.size());
  tbb::parallel_for(std::size_t(0), s.size(), [&](std::size_t i) {
    if (s.fixed[i]) return;
    Vec3 q = s.x[i];
    if (!projectToSurface(field, q, 1e-10 * size, 30)) return;
    Vec3 g;
    field.valueAndGradient(q, g);
    if (!(dot(g, g) > 0)) return;
    outOpt[i] = Particle{q, normalize(-g), s.sigma[i]};
  });
  std::vector<Particle> out;
  out.reserve(s.size());
  for (auto& p : outOpt)
    if (p) out.push_back(*p);
  return out;
}

}  // namespace

std::vector<Particle> sampleSurface(const Field& field, const ParticleOptions& options, ParticleStats* stats) {
  const auto clock0 = std::chrono::steady_clock::now();
  if (options.target < kMinParticles || options.target > kMaxParticles)
    throw Error("particle target " + std::to_string(options.target) + " is out of range; use " +
                std::to_string(kMinParticles) + " to " + std::to_string(kMaxParticles));
  if (options.iterations < 0) throw Error("particle iterations must not be negative");
  if (!std::isfinite(options.sigmaHat) || options.sigmaHat < 0)
    throw Error("particle sigmaHat must be a finite number >= 0 (0: from the target)");
  if (field.bounds().isEmpty()) throw Error("cannot place particles: the field is empty");

  ParticleStats st;
  const double size = field.size();

  // 1. Initial particles from isotropic random lines, in rounds of fixed size.
  LineCaster caster(field, options.seed);
  const std::size_t wantHits = std::min<std::size_t>(std::max<std::size_t>(options.target, 2000), 4000);
  constexpr std::size_t kRound = 256, kMaxLines = std::size_t(1) << 17, kGiveUpLines = std::size_t(1) << 14;
  std::vector<Vec3> hits;
  std::size_t crossings = 0, lines = 0;
  std::vector<LineResult> round(kRound);
  while (hits.size() < wantHits && lines < kMaxLines && !(crossings == 0 && lines >= kGiveUpLines)) {
    caster.castRound(lines, round);
    for (LineResult& r : round) {
      crossings += r.crossings;
      hits.insert(hits.end(), r.hits.begin(), r.hits.end());
    }
    lines += kRound;
  }
  if (hits.empty()) throw Error("cannot place particles: no surface found (the field never reaches 0.5)");
  const double area = caster.area(crossings, lines);

  // 2. Desired radius and count.
  std::size_t count = options.target;
  double sigmaHat = 0;
  if (options.sigmaHat > 0) {
    sigmaHat = std::min(options.sigmaHat, size / 4);
    count = std::size_t(std::clamp(std::round(particleCountFor(area, sigmaHat)), 1.0, double(kMaxParticles)));
  } else {
    sigmaHat = std::min(sigmaFor(area, double(count)), size / 4);
  }
  const Relaxation rx(sigmaHat, count, size, options.seed, options.iterations);
  State s;
  const std::size_t fromHits = std::min(count, hits.size());
  for (std::size_t i = 0; i < fromHits; ++i) s.push(hits[i], sigmaHat, i);
  if (count > hits.size()) {
    // Spawn the rest in the tangent disc of the area per hit around the hits.
    const std::size_t m = hits.size();
    const double rDisc = std::sqrt(area / (kPi * double(m)));
    std::vector<std::optional<Vec3>> extra(count - m);
    tbb::parallel_for(std::size_t(0), extra.size(), [&](std::size_t k) {
      const std::size_t i = m + k;
      const Vec3& base = hits[i % m];
      Vec3 g;
      field.valueAndGradient(base, g);
      if (!(dot(g, g) > 0)) return;
      Vec3 e1, e2;
      frame(normalize(g), e1, e2);
      Rng rng(options.seed, kTagSpawn, i, 0);
      const double r = rDisc * std::sqrt(rng.uniform()), a = 2 * kPi * rng.uniform();
      Vec3 q = base + e1 * (r * std::cos(a)) + e2 * (r * std::sin(a));
      if (projectToSurface(field, q, 1e-6 * sigmaHat, 20)) extra[k] = q;
    });
    for (std::size_t k = 0; k < extra.size(); ++k)
      if (extra[k]) s.push(*extra[k], sigmaHat, m + k);
  }
  std::uint64_t nextId = count;
  st.initial = s.size();
  st.seedSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();

  // 3. Relaxation, 4. final projection.
  relax(field, s, rx, nextId, st);
  std::vector<Particle> out = finish(field, s);

  st.area = area;
  st.sigmaHat = sigmaHat;
  st.lines = lines;
  st.hits = crossings;
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  if (stats) *stats = st;
  return out;
}

std::vector<Particle> resampleSurface(const Field& field, const std::vector<Particle>& before, const Box3& changed,
                                      double sigmaHat, const ParticleOptions& options, ParticleStats* stats) {
  const auto clock0 = std::chrono::steady_clock::now();
  if (!(sigmaHat > 0) || !std::isfinite(sigmaHat)) throw Error("resampling particles needs the earlier radius (> 0)");
  if (options.iterations < 0) throw Error("particle iterations must not be negative");
  ParticleStats st;
  st.sigmaHat = sigmaHat;
  const double size = field.size();
  // 1. The zone whose particles are made afresh: the change, and two radii around it so that
  //    the new particles settle among their neighbours; kept particles within reach of it
  //    (6 of the largest radii) repel them but stay put; the rest are passed through.
  double sMax = sigmaHat;
  for (const Particle& p : before) sMax = std::max(sMax, p.sigma);
  const Box3 zone = changed.grown(2 * sigmaHat), halo = zone.grown(6 * sMax);
  State s;
  std::vector<Particle> out;
  for (std::size_t i = 0; i < before.size(); ++i) {
    const Vec3& p = before[i].position;
    if (zone.contains(p)) continue;
    if (halo.contains(p)) s.push(p, before[i].sigma, i, true);
    else out.push_back(before[i]);
  }
  const std::size_t kept = s.size();
  // 2. New particles in the zone from random lines through it (Crofton's area of the surface
  //    there gives their count at the desired radius).
  const Box3 seedBox = zone.intersected(field.bounds());
  if (!seedBox.isEmpty()) {
    LineCaster caster(field, options.seed ^ 0x5eedull, &seedBox);
    constexpr std::size_t kRound = 64, kMaxLines = std::size_t(1) << 14;
    std::vector<Vec3> hits;
    std::size_t crossings = 0, lines = 0;
    std::vector<LineResult> round(kRound);
    // Enough lines for the area to within a few per cent, and at least the hits to seed from.
    auto enough = [&] {
      if (lines == 0) return false;
      const double area = caster.area(crossings, lines);
      return hits.size() >= std::max<std::size_t>(std::size_t(particleCountFor(area, sigmaHat)), 256) || lines >= kMaxLines;
    };
    while (!enough()) {
      caster.castRound(lines, round);
      for (LineResult& r : round) {
        crossings += r.crossings;
        for (const Vec3& h : r.hits)
          if (zone.contains(h)) hits.push_back(h);
      }
      lines += kRound;
    }
    const double area = caster.area(crossings, lines);
    const std::size_t count = std::min(hits.size(), std::size_t(std::round(particleCountFor(area, sigmaHat))));
    for (std::size_t i = 0; i < count; ++i) s.push(hits[i], sigmaHat, (std::uint64_t(1) << 40) + i);
    st.area = area, st.lines = lines, st.hits = crossings;
  }
  st.initial = s.size() - kept;
  st.seedSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  // 3. Relaxation of the new particles among the kept ones, 4. their final projection.
  if (s.size() > kept) {
    std::uint64_t nextId = (std::uint64_t(1) << 41);
    const Relaxation rx(sigmaHat, s.size(), size, options.seed, options.iterations);
    relax(field, s, rx, nextId, st);
  }
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.fixed[i]) out.push_back(before[s.id[i]]);
  for (Particle& p : finish(field, s)) out.push_back(p);
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  if (stats) *stats = st;
  return out;
}

}  // namespace blot::npr
