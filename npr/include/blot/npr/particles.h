// Particles that sample the iso-surface of a field (Witkin & Heckbert, SIGGRAPH 1994, with the
// constants of Wickbert; docs ALGORITHMS.md §4.1). The pen-and-ink renderer seeds its
// silhouettes, creases, strokes and stipples from them.
//
// Outline:
//  1. Initial particles: isotropic uniform random lines through the field's bounding sphere
//     (direction uniform on the sphere, offset uniform on the perpendicular disc), sampled at
//     kRaySteps even steps along the box diagonal; every crossing of f = 0.5 is refined by
//     Newton steps in double. The crossings of such lines are uniform over the surface, and
//     Crofton's formula gives the area: A = 2 pi Rb^2 hits / lines (Rb the sphere's radius).
//     If the lines give fewer hits than particles are wanted, extra particles are spawned at
//     random in the tangent disc (of the area per hit) around the hits and projected.
//  2. Spacing: sigmaHat (the desired repulsion radius) and the count N are tied by the
//     hexagonal packing at which the energy of a particle equals the target 0.8 alpha:
//       spacing d = kHexSpacing sigmaHat (kHexSpacing = 1.7786; only the first ring of six
//       lies inside the 3 sigma cut), and N = 2 A / (sqrt(3) d^2).
//     With sigmaHat = 0 it is chosen from the target and the area; with sigmaHat > 0 the
//     count follows from it (clamped to 1 .. 100000) and `target` only has to be in range.
//  3. Steps (explicit Euler, dt = 1/phi with each move clamped to 0.5 sigma_i; values and
//     gradients from the compiled program in float, in fixed batches of the grid order):
//     - attraction: v = u - ((grad F . u + phi F) / |grad F|^2) grad F, F = f - 0.5, phi = 15
//       (no constraint where |grad F| < 1e-2 / size);
//     - repulsion: E^i_j = alpha exp(-r^2 / 2 sigma_i^2) (1 - r^2 / 9 sigma_i^2) for r < 3 sigma_i,
//       alpha = 6; u_i = sum_j r_ij E^i_j + (sigma_i^2 / sigma_j^2) r_ij E^j_i (the erratum's
//       plus sign);
//     - radius: D_i = sum_j E^i_j, dD = -rho (D_i - 0.8 alpha), rho = 15,
//       dsigma = dD / (sum_j r^2 E^i_j / sigma_i^3 + beta / sigmaHat), beta = 10 taken in
//       units of 1/sigmaHat so that nothing depends on the model's scale;
//     - fission (|F| < 0.1, |v| < gamma sigma, gamma = 4, under a cap of 2 N): when
//       sigma_i > sigmaMax = 1.5 sigmaSplit, or D_i > nu 0.8 alpha (nu = 0.2) and
//       sigma_i > sigmaSplit; the child is offset at random in the tangent plane within
//       +-sigma_i / 2 and both radii are divided by sqrt(2);
//     - death (|F| < 0.1, |v| < gamma sigma): sigma_i < sigmaDie and rand() > sigma_i / sigmaDie.
//     Witkin-Heckbert's band [delta sigmaHat', sigmaHat'] (delta = 0.7) in which a particle
//     neither splits nor dies is centred (geometrically) on the desired radius:
//     sigmaSplit = sigmaHat / sqrt(delta), sigmaDie = sqrt(delta) sigmaHat, so a surface
//     sampled at the desired density is left alone and only holes and clumps are mended.
//     Fission and death run from the 5th step to 80 % of the steps; the last steps only relax.
//     Neighbours come from a hash grid of cell 3 max_i sigma_i (sorted cell keys).
//  4. Finally every particle is projected onto the surface by Newton steps in double and
//     given its outward normal; particles whose projection fails are dropped.
//
// Determinism: per-particle work runs in parallel (TBB) but every sum is taken in a fixed
// order, and random numbers come from counter-based streams (splitmix64 of seed, particle
// id and step), so a seed gives the same particles whatever the thread count.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "blot/npr/field.h"

namespace blot::npr {

struct Particle {
  Vec3 position, normal;  // normal: outward unit (= -grad / |grad|)
  double sigma = 0;       // repulsion radius
};

struct ParticleOptions {
  std::size_t target = 2000;  // desired particle count (kMinParticles .. kMaxParticles)
  std::uint64_t seed = 1;
  int iterations = 60;        // relaxation steps (>= 0)
  double sigmaHat = 0;        // desired repulsion radius; 0: from target and surface area
};

struct ParticleStats {
  std::size_t initial = 0, fissions = 0, deaths = 0;
  int iterations = 0;
  double seconds = 0;      // wall time of the whole call
  double seedSeconds = 0;  // of which the initial lines and particles
  double area = 0;      // surface area estimated from the initial lines (Crofton)
  double sigmaHat = 0;  // the desired repulsion radius used
  std::size_t lines = 0, hits = 0;  // initial lines cast and their surface crossings
};

inline constexpr std::size_t kMinParticles = 100, kMaxParticles = 100000;
// Spacing of the hexagonal packing, in units of sigma, at which a particle's energy is the
// target 0.8 alpha: the root of 6 exp(-c^2/2) (1 - c^2/9) = 0.8.
inline constexpr double kHexSpacing = 1.7786;
// Steps along the bounding-box diagonal at which the initial lines sample the field.
inline constexpr int kRaySteps = 768;

// The particle count that repulsion radius sigma implies on area A (hexagonal packing).
double particleCountFor(double area, double sigma);
// The repulsion radius that n particles on area A imply (the inverse of particleCountFor).
double sigmaFor(double area, double n);

// Samples the iso-surface of `field` with Witkin-Heckbert particles (see above). Throws
// blot::Error when options.target is out of range, iterations is negative, sigmaHat is
// negative or not finite, or the field has no surface the lines find.
std::vector<Particle> sampleSurface(const Field& field, const ParticleOptions& options,
                                    ParticleStats* stats = nullptr);

// The particles of `field` after a change confined to the world box `changed`, from `before`
// (a sampling of the field as it was, with desired radius `sigmaHat`, e.g. sampleSurface's):
// particles away from the change stay exactly where they are, since the surface there did not
// move; those in the change and two radii around it are dropped, the zone is seeded afresh by
// random lines through it (as many particles as its area holds at sigmaHat) and relaxed as in
// sampleSurface, with the kept particles around it repelling but not moving, and births and
// deaths only in the zone. `options` gives the seed and the steps (its target is not used).
std::vector<Particle> resampleSurface(const Field& field, const std::vector<Particle>& before, const Box3& changed,
                                      double sigmaHat, const ParticleOptions& options, ParticleStats* stats = nullptr);

}  // namespace blot::npr
