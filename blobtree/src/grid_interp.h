// C1 reconstruction of values on a regular 2D grid (row-major, node (i, j) at j nx + i):
// Catmull-Rom bicubic interpolation over the 4x4 nodes around a point, indices clamped at the
// border. Shared by the sketch templates (signed distance) and the relief height fields.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>

namespace blot::blobtree::detail {

// Catmull-Rom weights for the nodes at -1, 0, 1, 2 and their derivatives, u in [0, 1].
inline void catmullRom(double u, std::array<double, 4>& w, std::array<double, 4>& dw) {
  double u2 = u * u, u3 = u2 * u;
  w = {0.5 * (-u3 + 2 * u2 - u), 0.5 * (3 * u3 - 5 * u2 + 2), 0.5 * (-3 * u3 + 4 * u2 + u),
       0.5 * (u3 - u2)};
  dw = {0.5 * (-3 * u2 + 4 * u - 1), 0.5 * (9 * u2 - 10 * u), 0.5 * (-9 * u2 + 8 * u + 1),
        0.5 * (3 * u2 - 2 * u)};
}

// The interpolated value at grid coordinates (gx, gy) (node units, clamped to the grid) and
// its derivatives by gx and gy. Returns false when (gx, gy) was outside the grid (then the
// value is that of the nearest border point).
inline bool bicubic(const double* s, int nx, int ny, double gx, double gy, double& v, double& dx,
                    double& dy) {
  const bool inside = gx >= 0 && gy >= 0 && gx <= nx - 1 && gy <= ny - 1;
  gx = std::clamp(gx, 0.0, static_cast<double>(nx - 1));
  gy = std::clamp(gy, 0.0, static_cast<double>(ny - 1));
  const int i = std::min(static_cast<int>(gx), nx - 2), j = std::min(static_cast<int>(gy), ny - 2);
  std::array<double, 4> wx, dwx, wy, dwy;
  catmullRom(gx - i, wx, dwx);
  catmullRom(gy - j, wy, dwy);
  v = 0, dx = 0, dy = 0;
  for (int b = 0; b < 4; ++b) {
    const int jj = std::clamp(j - 1 + b, 0, ny - 1);
    double row = 0, drow = 0;
    for (int a = 0; a < 4; ++a) {
      const int ii = std::clamp(i - 1 + a, 0, nx - 1);
      const double x = s[static_cast<std::size_t>(jj) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(ii)];
      row += wx[static_cast<std::size_t>(a)] * x;
      drow += dwx[static_cast<std::size_t>(a)] * x;
    }
    v += wy[static_cast<std::size_t>(b)] * row;
    dx += wy[static_cast<std::size_t>(b)] * drow;
    dy += dwy[static_cast<std::size_t>(b)] * row;
  }
  return inside;
}

// The same with second derivatives: h[0] = d²/dgx², h[1] = d²/dgx dgy, h[2] = d²/dgy².
inline bool bicubic2(const double* s, int nx, int ny, double gx, double gy, double& v, double& dx,
                     double& dy, double h[3]) {
  const bool inside = gx >= 0 && gy >= 0 && gx <= nx - 1 && gy <= ny - 1;
  gx = std::clamp(gx, 0.0, static_cast<double>(nx - 1));
  gy = std::clamp(gy, 0.0, static_cast<double>(ny - 1));
  const int i = std::min(static_cast<int>(gx), nx - 2), j = std::min(static_cast<int>(gy), ny - 2);
  std::array<double, 4> wx, dwx, wy, dwy, ddwx, ddwy;
  catmullRom(gx - i, wx, dwx);
  catmullRom(gy - j, wy, dwy);
  // Second derivatives of the Catmull-Rom weights.
  auto second = [](double u, std::array<double, 4>& d) {
    d = {0.5 * (-6 * u + 4), 0.5 * (18 * u - 10), 0.5 * (-18 * u + 8), 0.5 * (6 * u - 2)};
  };
  second(gx - i, ddwx);
  second(gy - j, ddwy);
  v = dx = dy = h[0] = h[1] = h[2] = 0;
  for (int b = 0; b < 4; ++b) {
    const int jj = std::clamp(j - 1 + b, 0, ny - 1);
    double row = 0, drow = 0, ddrow = 0;
    for (int a = 0; a < 4; ++a) {
      const int ii = std::clamp(i - 1 + a, 0, nx - 1);
      const double x = s[static_cast<std::size_t>(jj) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(ii)];
      row += wx[static_cast<std::size_t>(a)] * x;
      drow += dwx[static_cast<std::size_t>(a)] * x;
      ddrow += ddwx[static_cast<std::size_t>(a)] * x;
    }
    const auto B = static_cast<std::size_t>(b);
    v += wy[B] * row;
    dx += wy[B] * drow;
    dy += dwy[B] * row;
    h[0] += wy[B] * ddrow;
    h[1] += dwy[B] * drow;
    h[2] += ddwy[B] * row;
  }
  return inside;
}

}  // namespace blot::blobtree::detail
