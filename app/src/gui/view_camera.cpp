#include "view_camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace blot::app::gui {

using blobtree::Mat3;

namespace {

struct Basis {
  Vec3 forward, right, up;
  double distance;
};

// The orthonormal camera basis exactly as view::ViewRays builds it.
Basis basis(const Camera& c) {
  Basis b;
  Vec3 d = c.target - c.eye;
  b.distance = blobtree::length(d);
  b.forward = blobtree::normalize(d);
  b.right = blobtree::normalize(blobtree::cross(b.forward, c.up));
  b.up = blobtree::cross(b.right, b.forward);
  return b;
}

}  // namespace

void ViewCamera::orbit(double yaw, double pitch) {
  // 1. Yaw about the world up axis, then pitch about the (yawed) right axis; both turn the
  //    eye's offset from the target and the up vector, so the basis stays orthonormal.
  Basis b = basis(cam_);
  const Mat3 ry = Mat3::rotation({0, 1, 0}, -yaw);
  Vec3 offset = ry * (cam_.eye - cam_.target), up = ry * b.up, right = ry * b.right;
  const Mat3 rp = Mat3::rotation(right, -pitch);
  offset = rp * offset, up = rp * up;
  cam_.eye = cam_.target + offset;
  cam_.up = blobtree::normalize(up);
  cam_ = blobtree::clampCamera(cam_);
}

void ViewCamera::pan(double dxPx, double dyPx, int heightPx) {
  // World size of a pixel on the plane through the target (as ViewRays::pixelSize).
  Basis b = basis(cam_);
  double px = cam_.projection == Camera::Projection::Orthographic
                  ? cam_.height / heightPx
                  : 2 * b.distance * std::tan(cam_.fov * std::numbers::pi / 360.0) / heightPx;
  // Dragging right moves the model right: the camera moves left (window y points down).
  Vec3 d = b.right * (-dxPx * px) + b.up * (dyPx * px);
  cam_.eye += d, cam_.target += d;
  // A long pan when zoomed out stops at the range scene files accept.
  cam_ = blobtree::clampCamera(cam_);
}

void ViewCamera::zoom(double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) return;
  if (cam_.projection == Camera::Projection::Orthographic) {
    cam_.height = std::clamp(cam_.height / factor, 1e-4, 1e5);
    return;
  }
  Basis b = basis(cam_);
  double dist = std::clamp(b.distance / factor, 1e-3, 1e5);
  cam_.eye = cam_.target - b.forward * dist;
  cam_ = blobtree::clampCamera(cam_);
}

void ViewCamera::standard(StandardView v) {
  double dist = blobtree::length(cam_.target - cam_.eye);
  switch (v) {
    case StandardView::Front: cam_.eye = cam_.target + Vec3{0, 0, dist}, cam_.up = {0, 1, 0}; break;
    case StandardView::Side: cam_.eye = cam_.target + Vec3{dist, 0, 0}, cam_.up = {0, 1, 0}; break;
    case StandardView::Top: cam_.eye = cam_.target + Vec3{0, dist, 0}, cam_.up = {0, 0, -1}; break;
  }
  cam_ = blobtree::clampCamera(cam_);
}

void ViewCamera::frame(const Box3& box) {
  if (box.isEmpty()) return;
  Basis b = basis(cam_);
  double r = 0.5 * blobtree::length(box.size());
  cam_.target = box.center();
  if (cam_.projection == Camera::Projection::Orthographic) {
    cam_.height = 2 * r / 0.7;
    cam_.eye = cam_.target - b.forward * std::max(b.distance, 3 * r);
  } else {
    double half = cam_.fov * std::numbers::pi / 360.0;
    cam_.eye = cam_.target - b.forward * (r / 0.7 / std::tan(half));
  }
  cam_ = blobtree::clampCamera(cam_);
}

Mat4 ViewCamera::viewMatrix(const Vec3& modelOrigin) const {
  // The look-at matrix: rows right, up, -forward; the eye at the origin.
  Basis b = basis(cam_);
  const Vec3 e = cam_.eye - modelOrigin;
  Mat4 m{};
  m[0] = float(b.right.x), m[4] = float(b.right.y), m[8] = float(b.right.z);
  m[1] = float(b.up.x), m[5] = float(b.up.y), m[9] = float(b.up.z);
  m[2] = float(-b.forward.x), m[6] = float(-b.forward.y), m[10] = float(-b.forward.z);
  m[12] = float(-blobtree::dot(b.right, e));
  m[13] = float(-blobtree::dot(b.up, e));
  m[14] = float(blobtree::dot(b.forward, e));
  m[15] = 1;
  return m;
}

Mat4 ViewCamera::projectionMatrix(double aspect, const Box3& bounds) const {
  // Near and far planes from the model's bounding sphere seen along the view direction.
  Basis b = basis(cam_);
  double nearP = 0.01, farP = 100, orthoNear = -100;
  if (!bounds.isEmpty()) {
    double r = 0.5 * blobtree::length(bounds.size()) + 1e-3;
    double c = blobtree::dot(bounds.center() - cam_.eye, b.forward);
    farP = std::max(c + r, 1e-2) * 1.05;
    nearP = std::max(c - r, farP * 1e-4) * 0.95;
    orthoNear = c - 1.05 * r;  // an orthographic view may start behind the eye
  } else {
    farP = std::max(100.0, 4 * b.distance);
    nearP = farP * 1e-4;
    orthoNear = -farP;
  }
  Mat4 m{};
  const float n = float(nearP), f = float(farP);
  if (cam_.projection == Camera::Projection::Orthographic) {
    // Orthographic: `height` world units span the window height.
    const float h = float(0.5 * cam_.height), w = float(aspect) * h;
    const float n2 = float(orthoNear);
    m[0] = 1 / w, m[5] = 1 / h, m[10] = -2 / (f - n2), m[14] = -(f + n2) / (f - n2), m[15] = 1;
    return m;
  }
  // Perspective: the vertical field of view spans the window height (as ViewRays).
  const float t = float(1 / std::tan(cam_.fov * std::numbers::pi / 360.0));
  m[0] = t / float(aspect), m[5] = t, m[10] = (f + n) / (n - f), m[11] = -1, m[14] = 2 * f * n / (n - f);
  return m;
}

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  return r;
}

}  // namespace blot::app::gui
