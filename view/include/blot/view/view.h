// A view: a camera and a window size, mapping window pixels (x right, y down, origin
// top-left) to rays and to points on planes facing the viewer, and world points back to
// pixels. The same conventions serve the stroke file, `blot sketch`, the renderer, the
// pen-and-ink drawings and the app.
//
// Perspective: the vertical field of view spans the window height; orthographic: `height`
// world units span it. Pixel coordinates are continuous (the window's top-left corner is
// (0, 0), its bottom-right (width, height)).
#pragma once

#include "blot/blobtree/math.h"
#include "blot/blobtree/scene.h"
#include "blot/blobtree/vec2.h"

namespace blot::view {

using blobtree::Box3;
using blobtree::Camera;
using blobtree::Vec2;
using blobtree::Vec3;

struct View {
  int width = 1280, height = 800;
  Camera camera;
};

struct Ray {
  Vec3 origin, dir;  // dir is a unit vector
  Vec3 at(double t) const { return origin + dir * t; }
};

class ViewRays {
 public:
  explicit ViewRays(const View& v);

  Ray ray(double px, double py) const;
  // The point under pixel (px, py) on the plane through `p` that faces the viewer.
  Vec3 onViewPlane(double px, double py, const Vec3& p) const;
  // Pixel coordinates of a world point (perspective: in front of the eye).
  Vec2 project(const Vec3& p) const;
  // World length of one pixel on the view plane through p.
  double pixelSize(const Vec3& p) const;
  // A pixel's width at the eye and its growth per unit distance (orthographic: the width
  // only; perspective: the growth only), for rays' footprints.
  void pixelFootprint(double& width, double& spread) const;

  // Camera basis: right, up and forward (towards the scene); the view planes' normal
  // towards the viewer is -forward = right x up.
  const Vec3& right() const { return right_; }
  const Vec3& up() const { return up_; }
  const Vec3& forward() const { return forward_; }
  const Vec3& eye() const { return eye_; }
  const View& view() const { return view_; }

 private:
  View view_;
  Vec3 eye_, right_, up_, forward_;
  double tanHalf_ = 1, aspect_ = 1;
};

}  // namespace blot::view
