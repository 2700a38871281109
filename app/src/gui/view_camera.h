// The modeler's view: the scene's camera (blobtree::Camera, the same one view::ViewRays
// turns into rays, so the GL image and the sketcher agree pixel for pixel) and the one-pointer
// navigation on it: orbit about the target, pan in the view plane, zoom, and the front, side
// and top views.
#pragma once

#include <array>

#include "blot/blobtree/math.h"
#include "blot/blobtree/scene.h"

namespace blot::app::gui {

using blobtree::Box3;
using blobtree::Camera;
using blobtree::Vec3;

using Mat4 = std::array<float, 16>;  // column-major, as OpenGL takes it

enum class StandardView { Front, Side, Top };

class ViewCamera {
 public:
  explicit ViewCamera(const Camera& c = {}) : cam_(c) {}

  const Camera& camera() const { return cam_; }
  void set(const Camera& c) { cam_ = c; }

  // Orbit about the target by yaw (about the world up axis +y) and pitch (about the view's
  // right axis), radians. The up vector turns with the view, so the poles can be crossed.
  void orbit(double yaw, double pitch);
  // Pan: moves eye and target by (dx, dy) window pixels of a window `height` pixels tall,
  // measured on the plane through the target (the target stays under the pointer).
  void pan(double dxPx, double dyPx, int heightPx);
  // Zoom by a factor > 1 (closer) or < 1: perspective moves the eye along the view direction,
  // orthographic scales the visible height.
  void zoom(double factor);
  // Looks at the target from the front (+z), the right side (+x) or the top (+y), at the
  // current distance.
  void standard(StandardView v);
  // Frames a box: the target at its centre, the distance so that it fills ~70% of the view.
  void frame(const Box3& box);

  // OpenGL matrices for a window of the given aspect ratio (width / height); near and far
  // planes bracket `bounds` (the model's box).
  // The view of geometry given relative to `modelOrigin` (a far mesh's origin): the eye's
  // offset from it is taken in double, so the float matrix stays exact.
  Mat4 viewMatrix(const Vec3& modelOrigin = {}) const;
  Mat4 projectionMatrix(double aspect, const Box3& bounds) const;

 private:
  Camera cam_;
};

Mat4 multiply(const Mat4& a, const Mat4& b);

}  // namespace blot::app::gui
