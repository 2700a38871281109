// Batch evaluation of the sketch primitives and reliefs for the compiled program (program.cpp):
// the same fields as SketchPrimitive::value (sketch_primitive.cpp: Schmidt, Wyvill, Sousa &
// Jorge, SBIM 2005; Schmidt & Wyvill, GRAPHITE 2005) and ReliefPrimitive::value
// (relief_primitive.cpp), in float over a whole batch, in three passes
// that the compiler vectorises where it can:
//   1. the affine map to plane coordinates, in double (large translations, points far out),
//      rounded to float: plane coordinates are small wherever the field is not 0;
//   2. the template's (and the relief's height field's) Catmull-Rom bicubic look-up on a float
//      grid, padded so that the 4x4 stencil needs no clamped indices;
//   3. the primitive's formula, its kernel and the gradient, taken back to the frame's
//      coordinates through the transpose of the map.
#include <algorithm>
#include <cmath>

#include "blot/blobtree/isa.h"
#include "isa_dispatch.h"
#include "field_math.h"
#include "relief_primitive.h"
#include "sketch_primitive.h"

namespace blot::blobtree::detail {

PaddedGrid PaddedGrid::of(const std::vector<double>& nodes, int nx, int ny, const Box2& box,
                          double cell) {
  PaddedGrid g;
  g.nx = nx, g.ny = ny, g.stride = nx + 2;
  g.lox = box.lo.x, g.loy = box.lo.y, g.invCell = 1 / cell;
  g.v.resize(std::size_t(nx + 2) * std::size_t(ny + 2));
  for (int j = -1; j <= ny; ++j)
    for (int i = -1; i <= nx; ++i) {
      const int ci = std::clamp(i, 0, nx - 1), cj = std::clamp(j, 0, ny - 1);
      g.v[std::size_t(j + 1) * std::size_t(g.stride) + std::size_t(i + 1)] =
          float(nodes[std::size_t(cj) * std::size_t(nx) + std::size_t(ci)]);
    }
  return g;
}

namespace {

// The Catmull-Rom bicubic of grid_interp.h in float on a padded grid, for m <= kPlanarBatch
// points at grid coordinates (u[i], w[i]), per grid unit: the value; from order 1 its first
// derivatives (su, sw); at order 2 also the second ones (suu, suw, sww). Derivatives are 0
// outside the grid, where the value is the nearest border point's. Two passes, so that both
// vectorise: the stencil's corner and offsets per point, then the weights and the 16 taps.
template <int Order>
void bicubicBatch(const PaddedGrid& g, const float* __restrict u, const float* __restrict w,
                  std::size_t m, float* __restrict s, float* __restrict su, float* __restrict sw,
                  float* __restrict suu = nullptr, float* __restrict suw = nullptr,
                  float* __restrict sww = nullptr) {
  const float umax = float(g.nx - 1), wmax = float(g.ny - 1);
  const int imax = g.nx - 2, jmax = g.ny - 2, stride = g.stride;
  const float* __restrict V = g.v.data();
  alignas(64) int base[kPlanarBatch];
  alignas(64) float in[kPlanarBatch], A[kPlanarBatch], C[kPlanarBatch];
  // 1. The cell (i, j) holding the point, clamped to the grid, and the offsets in it. Node
  //    (i - 1 + a, j - 1 + b) is at padded index (j + b) stride + i + a.
  for (std::size_t k = 0; k < m; ++k) {
    in[k] = u[k] >= 0.f && w[k] >= 0.f && u[k] <= umax && w[k] <= wmax ? 1.f : 0.f;
    const float gu = std::clamp(u[k], 0.f, umax), gw = std::clamp(w[k], 0.f, wmax);
    const int i = std::min(int(gu), imax), j = std::min(int(gw), jmax);
    A[k] = gu - float(i), C[k] = gw - float(j);
    base[k] = j * stride + i;
  }
  // 2. Catmull-Rom weights of the nodes at -1, 0, 1, 2 along each axis (and their
  //    derivatives), and the 16 taps: q[b] is row b weighted along u.
  for (std::size_t k = 0; k < m; ++k) {
    const float a = A[k], c = C[k], a2 = a * a, a3 = a2 * a, c2 = c * c, c3 = c2 * c;
    const float x[4] = {0.5f * (-a3 + 2 * a2 - a), 0.5f * (3 * a3 - 5 * a2 + 2),
                        0.5f * (-3 * a3 + 4 * a2 + a), 0.5f * (a3 - a2)};
    const float y[4] = {0.5f * (-c3 + 2 * c2 - c), 0.5f * (3 * c3 - 5 * c2 + 2),
                        0.5f * (-3 * c3 + 4 * c2 + c), 0.5f * (c3 - c2)};
    const float* r = V + base[k];
    float t[4][4];
    for (int b = 0; b < 4; ++b)
      for (int i = 0; i < 4; ++i) t[b][i] = r[b * stride + i];
    float q[4];
    for (int b = 0; b < 4; ++b)
      q[b] = x[0] * t[b][0] + x[1] * t[b][1] + x[2] * t[b][2] + x[3] * t[b][3];
    s[k] = y[0] * q[0] + y[1] * q[1] + y[2] * q[2] + y[3] * q[3];
    if constexpr (Order >= 1) {
      const float dx[4] = {0.5f * (-3 * a2 + 4 * a - 1), 0.5f * (9 * a2 - 10 * a),
                           0.5f * (-9 * a2 + 8 * a + 1), 0.5f * (3 * a2 - 2 * a)};
      const float dy[4] = {0.5f * (-3 * c2 + 4 * c - 1), 0.5f * (9 * c2 - 10 * c),
                           0.5f * (-9 * c2 + 8 * c + 1), 0.5f * (3 * c2 - 2 * c)};
      float e[4];
      for (int b = 0; b < 4; ++b)
        e[b] = dx[0] * t[b][0] + dx[1] * t[b][1] + dx[2] * t[b][2] + dx[3] * t[b][3];
      su[k] = in[k] * (y[0] * e[0] + y[1] * e[1] + y[2] * e[2] + y[3] * e[3]);
      sw[k] = in[k] * (dy[0] * q[0] + dy[1] * q[1] + dy[2] * q[2] + dy[3] * q[3]);
      if constexpr (Order >= 2) {
        const float ddx[4] = {0.5f * (-6 * a + 4), 0.5f * (18 * a - 10), 0.5f * (-18 * a + 8),
                              0.5f * (6 * a - 2)};
        const float ddy[4] = {0.5f * (-6 * c + 4), 0.5f * (18 * c - 10), 0.5f * (-18 * c + 8),
                              0.5f * (6 * c - 2)};
        float h[4];
        for (int b = 0; b < 4; ++b)
          h[b] = ddx[0] * t[b][0] + ddx[1] * t[b][1] + ddx[2] * t[b][2] + ddx[3] * t[b][3];
        suu[k] = in[k] * (y[0] * h[0] + y[1] * h[1] + y[2] * h[2] + y[3] * h[3]);
        suw[k] = in[k] * (dy[0] * e[0] + dy[1] * e[1] + dy[2] * e[2] + dy[3] * e[3]);
        sww[k] = in[k] * (ddy[0] * q[0] + ddy[1] * q[1] + ddy[2] * q[2] + ddy[3] * q[3]);
      }
    } else {
      su[k] = sw[k] = 0.f;  // not asked for
    }
  }
}

// g(t) = K(t^2) and dg/dt for t in [0, 1].
template <Kernel K>
inline float kernelOf(float t, float& dgdt) {
  float dg2;
  const float g = K == Kernel::Wyvill ? wyvillKernel(t * t, dg2) : softKernel(t * t, dg2);
  dgdt = 2 * t * dg2;
  return g;
}

// The map from a batch's points to a primitive's plane coordinates: plane = P x + c for the
// offsets x, with P = E A (E's rows the plane axes) and c = E (A o + b - origin) for the
// batch's origin o, in double.
struct PlaneMap {
  double P[9], c[3];
  PlaneMap(const Vec3& ex, const Vec3& ey, const Vec3& ez, const Vec3& origin, const double* A,
           const double* b, const double* o) {
    const Vec3 E[3] = {ex, ey, ez};
    const Vec3 ob{A[0] * o[0] + A[1] * o[1] + A[2] * o[2] + b[0],
                  A[3] * o[0] + A[4] * o[1] + A[5] * o[2] + b[1],
                  A[6] * o[0] + A[7] * o[1] + A[8] * o[2] + b[2]};
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k)
        P[r * 3 + k] = E[r].x * A[k] + E[r].y * A[3 + k] + E[r].z * A[6 + k];
      c[r] = dot(E[r], ob - origin);
    }
  }
  // Row r of the map at point i, rounded to float.
  float at(int r, const PlanarBatch& q, std::size_t i) const {
    return float(P[r * 3] * double(q.x[i]) + P[r * 3 + 1] * double(q.y[i]) +
                 P[r * 3 + 2] * double(q.z[i]) + c[r]);
  }
  // Gradients in plane coordinates taken back to the frame's: P^T g.
  void gradients(const float* gx, const float* gy, const float* gz, const PlanarBatch& q,
                 std::size_t m) const {
    for (std::size_t i = 0; i < m; ++i) {
      const float x = gx[i], y = gy[i], z = gz[i];
      q.gx[i] = float(P[0] * x + P[3] * y + P[6] * z);
      q.gy[i] = float(P[1] * x + P[4] * y + P[7] * z);
      q.gz[i] = float(P[2] * x + P[5] * y + P[8] * z);
    }
  }
};

// A primitive's batch body (Kernels::body<G>), built per instruction set (isa_dispatch.h).
template <class Kernels>
struct BatchRunner {
  template <class Prim>
  static void run(const Prim& p, const double* A, const double* b, const PlanarBatch& q) {
    q.gx ? Kernels::template body<true>(p, A, b, q) : Kernels::template body<false>(p, A, b, q);
  }
};
template <class Kernels, class Prim>
void dispatch(const Prim& p, const double* A, const double* b, const PlanarBatch& q) {
  runFor<BatchRunner<Kernels>>(activeIsa(), p, A, b, q);
}

}  // namespace

// The sketch primitives' batch body.
struct SketchBatchKernels {
  template <bool G>
  static inline void body(const SketchPrimitive& p, const double* A, const double* b,
                          const PlanarBatch& q) {
    const std::size_t m = std::min(q.m, kPlanarBatch);
    // 1. Plane coordinates.
    const PlaneMap map(p.ex_, p.ey_, p.ez_, p.origin_, A, b, q.origin);
    alignas(64) float px[kPlanarBatch], py[kPlanarBatch], pz[kPlanarBatch];
    for (std::size_t i = 0; i < m; ++i)
      px[i] = map.at(0, q, i), py[i] = map.at(1, q, i), pz[i] = map.at(2, q, i);
    // 2. The template at (x, y), or at (side r, y) about a revolution's axis, in grid units.
    alignas(64) float u[kPlanarBatch], w[kPlanarBatch], s[kPlanarBatch], su[kPlanarBatch],
        sw[kPlanarBatch];
    alignas(64) float rr[kPlanarBatch];
    const float lox = float(p.grid_.lox), loy = float(p.grid_.loy), inv = float(p.grid_.invCell),
                side = float(p.side_);
    if (p.type_ == NodeType::Revolution) {
      for (std::size_t i = 0; i < m; ++i) {
        rr[i] = std::sqrt(px[i] * px[i] + pz[i] * pz[i]);
        u[i] = (side * rr[i] - lox) * inv, w[i] = (py[i] - loy) * inv;
      }
    } else {
      for (std::size_t i = 0; i < m; ++i) u[i] = (px[i] - lox) * inv, w[i] = (py[i] - loy) * inv;
    }
    bicubicBatch<G ? 1 : 0>(p.grid_, u, w, m, s, su, sw);
    // 3. The field and its gradient in plane coordinates (gp), then in the frame's.
    constexpr bool grad = G;
    alignas(64) float gpx[kPlanarBatch], gpy[kPlanarBatch], gpz[kPlanarBatch];
    const float R = float(p.R_), t0 = float(p.t0_), invCellF = inv;
    auto run = [&](auto kernelTag) {
      constexpr Kernel K = decltype(kernelTag)::value;
      switch (p.type_) {
        case NodeType::Inflation: {
          // g3 = D (2 Dmax - D) - (z / w)^2, D = -s; t = (t0 R' - g3) / R'.
          const float dmax = float(p.dmax_), Rp = float(p.Rp_),
                      iw2 = float(1 / (p.width_ * p.width_));
          for (std::size_t i = 0; i < m; ++i) {
            const float D = -s[i];
            const float g3 = D * (2 * dmax - D) - pz[i] * pz[i] * iw2;
            const float t = (t0 * Rp - g3) / Rp;
            const float tc = std::clamp(t, 0.f, 1.f);
            float dgdt;
            const float f = kernelOf<K>(tc, dgdt);
            const bool live = t > 0.f && t < 1.f;
            q.v[i] = t >= 1.f ? 0.f : (t <= 0.f ? 1.f : f);
            // dg3/dD = 2 Dmax - 2 D and dD = -ds; dt = -dg3 / R'.
            const float a = live ? (2 * dmax - 2 * D) * dgdt / Rp : 0.f;
            gpx[i] = a * su[i] * invCellF, gpy[i] = a * sw[i] * invCellF;
            gpz[i] = live ? dgdt * (2 * pz[i] * iw2) / Rp : 0.f;
          }
          break;
        }
        case NodeType::Sweep: {
          const float shift = t0 * R, hz = float(p.half_) - t0 * R;
          for (std::size_t i = 0; i < m; ++i) {
            const float dA = std::max(0.f, s[i] + shift);
            const float dz = std::max(0.f, std::abs(pz[i]) - hz);
            float d, ga, gz;  // d and its partial derivatives by dA and dz
            if (p.round_) {
              d = std::sqrt(dA * dA + dz * dz);
              const float id = d > 0.f ? 1 / d : 0.f;
              ga = dA * id, gz = dz * id;
            } else {
              d = std::max(dA, dz);
              ga = dA >= dz ? 1.f : 0.f, gz = 1 - ga;
            }
            const float t = d / R;
            float dgdt;
            const float f = kernelOf<K>(std::min(t, 1.f), dgdt);
            const bool live = t < 1.f && d > 0.f;
            q.v[i] = t >= 1.f ? 0.f : f;
            const float k = live ? dgdt / R : 0.f;
            gpx[i] = dA > 0.f ? k * ga * su[i] * invCellF : 0.f;
            gpy[i] = dA > 0.f ? k * ga * sw[i] * invCellF : 0.f;
            gpz[i] = dz > 0.f ? k * gz * (pz[i] >= 0.f ? 1.f : -1.f) : 0.f;
          }
          break;
        }
        default: {  // revolution: f = g(dA / R), dA = max(0, s + t0 R) at (side r, y)
          const float shift = t0 * R;
          for (std::size_t i = 0; i < m; ++i) {
            const float dA = std::max(0.f, s[i] + shift);
            const float t = dA / R;
            float dgdt;
            const float f = kernelOf<K>(std::min(t, 1.f), dgdt);
            q.v[i] = t >= 1.f ? 0.f : f;
            const float k = t < 1.f && dA > 0.f ? dgdt / R : 0.f;
            // d/dx = ds/du side x / r (0 on the axis).
            const float gu = rr[i] > 1e-12f ? k * su[i] * invCellF * side / rr[i] : 0.f;
            gpx[i] = gu * px[i], gpy[i] = k * sw[i] * invCellF, gpz[i] = gu * pz[i];
          }
          break;
        }
      }
    };
    if (p.kernel_ == Kernel::Wyvill)
      run(std::integral_constant<Kernel, Kernel::Wyvill>{});
    else
      run(std::integral_constant<Kernel, Kernel::SoftObject>{});
    if constexpr (grad) map.gradients(gpx, gpy, gpz, q, m);
  }
};

void SketchPrimitive::evaluateBatch(const double* A, const double* b, const PlanarBatch& q) const {
  dispatch<SketchBatchKernels>(*this, A, b, q);
}

// The relief's field (relief_primitive.h) over a batch: the region's distance s and the
// height φ with its slope (and curvature, for gradients) from their float grids, then the
// shell's distance, kernel and gradient.
struct ReliefBatchKernels {
  template <bool G>
  static inline void body(const ReliefPrimitive& p, const double* A, const double* b,
                          const PlanarBatch& q) {
    const std::size_t m = std::min(q.m, kPlanarBatch);
    // 1. Plane coordinates (in grid units in the plane).
    const PlaneMap map(p.ex_, p.ey_, p.ez_, p.origin_, A, b, q.origin);
    alignas(64) float u[kPlanarBatch], w[kPlanarBatch], pz[kPlanarBatch];
    const float lox = float(p.region_.lox), loy = float(p.region_.loy),
                inv = float(p.region_.invCell);
    for (std::size_t i = 0; i < m; ++i)
      u[i] = (map.at(0, q, i) - lox) * inv, w[i] = (map.at(1, q, i) - loy) * inv,
      pz[i] = map.at(2, q, i);
    // 2. The region's distance, and φ with its derivatives (per grid unit).
    alignas(64) float s[kPlanarBatch], su[kPlanarBatch], sw[kPlanarBatch];
    alignas(64) float phi[kPlanarBatch], fu[kPlanarBatch], fw[kPlanarBatch], fuu[kPlanarBatch],
        fuw[kPlanarBatch], fww[kPlanarBatch];
    bicubicBatch<G ? 1 : 0>(p.region_, u, w, m, s, su, sw);
    if constexpr (G)
      bicubicBatch<2>(p.heights_, u, w, m, phi, fu, fw, fuu, fuw, fww);
    else
      bicubicBatch<1>(p.heights_, u, w, m, phi, fu, fw);
    // 3. d = |(max(0, s + t/2), e)| - t/2 with e = (z - φ) / N, N = sqrt(1 + |∇φ|²), and
    //    f = g(clamp(t0 + d / R, 0, 1)).
    const float R = float(p.R_), t0 = float(p.t0_), half = float(p.half_), reach = (1 - t0) * R;
    alignas(64) float gpx[kPlanarBatch], gpy[kPlanarBatch], gpz[kPlanarBatch];
    const Kernel kern = p.kernel_;
    for (std::size_t i = 0; i < m; ++i) {
      const float gx = fu[i] * inv, gy = fw[i] * inv;
      const float N = std::sqrt(1 + gx * gx + gy * gy);
      const float dz = pz[i] - phi[i], e = dz / N;
      // The shell: d = |(a, e)| - t/2; a solid: the rounded box of the region and the height
      // range [base, φ], base = -t S (ReliefPrimitive::value). wa, we weigh grad s and grad e
      // (a solid's lower face: grad (base - z) = -e_z, then `top` is false).
      float dd, wa, we;
      bool top = true;
      if (p.solid_) {
        const float below = -2 * half - pz[i];
        top = e >= below;
        const float qx = s[i] + half, qy = std::max(e, below) + half;
        const float ox = std::max(qx, 0.f), oy = std::max(qy, 0.f), len = std::sqrt(ox * ox + oy * oy);
        dd = len + std::min(std::max(qx, qy), 0.f) - half;
        const float il = len > 0.f ? 1 / len : 0.f;
        wa = len > 0.f ? ox * il : (qx > qy ? 1.f : 0.f), we = len > 0.f ? oy * il : (qx > qy ? 0.f : 1.f);
      } else {
        const float a = std::max(0.f, s[i] + half), len = std::sqrt(a * a + e * e);
        dd = len - half;
        const float il = len > 0.f ? 1 / len : 0.f;
        wa = a * il, we = e * il;
      }
      const float t = t0 + dd / R;
      const float tc = std::clamp(t, 0.f, 1.f);
      float dg2;
      const float f =
          kern == Kernel::Wyvill ? wyvillKernel(tc * tc, dg2) : softKernel(tc * tc, dg2);
      const bool off = s[i] >= reach || t >= 1.f;
      q.v[i] = off ? 0.f : (t <= 0.f ? 1.f : f);
      if constexpr (G) {
        const bool live = !off && t > 0.f && (wa != 0.f || we != 0.f);
        const float k = live ? 2 * tc * dg2 / R : 0.f;
        const float i2 = inv * inv;
        const float hxx = fuu[i] * i2, hxy = fuw[i] * i2, hyy = fww[i] * i2;
        const float Nx = (hxx * gx + hxy * gy) / N, Ny = (hxy * gx + hyy * gy) / N;
        const float ex = top ? -gx / N - dz / (N * N) * Nx : 0.f, ey = top ? -gy / N - dz / (N * N) * Ny : 0.f;
        gpx[i] = k * (wa * su[i] * inv + we * ex);
        gpy[i] = k * (wa * sw[i] * inv + we * ey);
        gpz[i] = k * (we * (top ? 1 / N : -1.f));
      }
    }
    if constexpr (G) map.gradients(gpx, gpy, gpz, q, m);
  }
};

void ReliefPrimitive::evaluateBatch(const double* A, const double* b, const PlanarBatch& q) const {
  dispatch<ReliefBatchKernels>(*this, A, b, q);
}

}  // namespace blot::blobtree::detail
