#include "blot/view/view.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace blot::view {

ViewRays::ViewRays(const View& v) : view_(v), eye_(v.camera.eye) {
  // An orthonormal camera basis from eye, target and up (the loader rejects degenerate ones).
  forward_ = blobtree::normalize(v.camera.target - v.camera.eye);
  right_ = blobtree::normalize(blobtree::cross(forward_, v.camera.up));
  up_ = blobtree::cross(right_, forward_);
  tanHalf_ = std::tan(v.camera.fov * std::numbers::pi / 360.0);
  aspect_ = double(v.width) / double(v.height);
}

Ray ViewRays::ray(double px, double py) const {
  // Normalised device coordinates in [-1, 1], y up.
  const double nx = 2 * px / view_.width - 1, ny = 1 - 2 * py / view_.height;
  if (view_.camera.projection == Camera::Projection::Orthographic) {
    const double h = 0.5 * view_.camera.height;
    return {eye_ + right_ * (nx * aspect_ * h) + up_ * (ny * h), forward_};
  }
  Vec3 d = forward_ + right_ * (nx * aspect_ * tanHalf_) + up_ * (ny * tanHalf_);
  return {eye_, blobtree::normalize(d)};
}

Vec3 ViewRays::onViewPlane(double px, double py, const Vec3& p) const {
  // Intersect the pixel's ray with the plane {x : (x - p) . forward = 0}.
  Ray r = ray(px, py);
  double t = blobtree::dot(p - r.origin, forward_) / blobtree::dot(r.dir, forward_);
  return r.at(t);
}

Vec2 ViewRays::project(const Vec3& p) const {
  Vec3 q = p - eye_;
  double x = blobtree::dot(q, right_), y = blobtree::dot(q, up_), z = blobtree::dot(q, forward_);
  double nx, ny;
  if (view_.camera.projection == Camera::Projection::Orthographic) {
    const double h = 0.5 * view_.camera.height;
    nx = x / (aspect_ * h), ny = y / h;
  } else {
    nx = x / (z * aspect_ * tanHalf_), ny = y / (z * tanHalf_);
  }
  return {(nx + 1) * 0.5 * view_.width, (1 - ny) * 0.5 * view_.height};
}

void ViewRays::pixelFootprint(double& width, double& spread) const {
  if (view_.camera.projection == Camera::Projection::Orthographic) {
    width = view_.camera.height / view_.height, spread = 0;
  } else {
    width = 0, spread = 2 * tanHalf_ / view_.height;
  }
}

double ViewRays::pixelSize(const Vec3& p) const {
  if (view_.camera.projection == Camera::Projection::Orthographic)
    return view_.camera.height / view_.height;
  double depth = blobtree::dot(p - eye_, forward_);
  return 2 * depth * tanHalf_ / view_.height;
}

}  // namespace blot::view
