// The drawing board (RegionSketch, Liu, Hou, Hao & Qin, §5: "semi-transparent drawing boards"): a plane
// placed in the scene on which open strokes become 3D strokes (patch strokes, the sketcher's
// patch-stroke action, seed 001), where there is no surface to draw on — a fin standing out of
// a body, a sail beside a mast.
#include <imgui.h>

#include <cmath>

#include "blot/view/view.h"
#include "modeler.h"

namespace blot::app::gui {

void Modeler::placeBoard(const std::string& how) {
  if (how == "off") {
    board_.reset();
    setStatus("Drawing board put away: open strokes are drawn on the model's surface again.");
    return;
  }
  // 1. Through the surface point under the canvas centre, else the model's centre, else the
  //    origin.
  const view::View v = view();
  const Rect area = canvasArea();
  const view::ViewRays rays(v);
  Vec3 point{0, 0, 0};
  const blobtree::Box3 b = doc_.tree().worldBounds();
  const view::Ray r = rays.ray(0.5 * (area.x0 + area.x1), 0.5 * (area.y0 + area.y1));
  if (!doc_.tree().empty()) {
    if (auto t = surface().cast(r)) point = r.at(*t);
    else if (!b.isEmpty()) point = (b.lo + b.hi) * 0.5;
  }
  // 2. Facing the view, or along a standard view's axis.
  Vec3 normal{0, 0, 1};
  if (how == "view") normal = -r.dir;
  if (how == "side") normal = {1, 0, 0};
  if (how == "top") normal = {0, 1, 0};
  board_ = sketch::DrawingBoard{point, blobtree::normalize(normal)};
  setStatus("Drawing board placed (" + how + "): open strokes are 3D strokes on it; two that cross make a surface "
            "patch, and each stroke near it fits it again. View > Drawing board > Off (B) puts it away.");
}

void Modeler::drawBoard(ImDrawList* dl) const {
  if (!board_) return;
  // A square about the model's size, centred on the board's point, in its plane.
  const blobtree::Box3 b = doc_.tree().worldBounds();
  const double half = b.isEmpty() ? 2.0 : std::max(0.5 * blobtree::length(b.hi - b.lo), 0.5);
  Vec3 e0, e1;
  blobtree::orthonormalFrame(board_->normal, e0, e1);
  const view::View v = view();
  const view::ViewRays rays(v);
  const view::Ray centre = rays.ray(0.5 * v.width, 0.5 * v.height);
  ImVec2 q[4];
  for (int i = 0; i < 4; ++i) {
    const double s = i == 0 || i == 3 ? -1 : 1, t = i < 2 ? -1 : 1;
    const Vec3 corner = board_->point + e0 * (s * half) + e1 * (t * half);
    if (!(blobtree::dot(corner - centre.origin, centre.dir) > 0)) return;  // behind the camera: not drawn
    const blobtree::Vec2 p = rays.project(corner);
    q[i] = ImVec2(float(p.x), float(p.y));
  }
  dl->AddQuadFilled(q[0], q[1], q[2], q[3], IM_COL32(90, 140, 220, 45));
  dl->AddQuad(q[0], q[1], q[2], q[3], IM_COL32(60, 100, 190, 160), 1.5f);
}

bool Modeler::hasPatchStrokeTarget() const {
  const blobtree::Tree& t = doc_.tree();
  if (t.empty()) return false;
  for (NodeId id : t.subtree(t.root()))
    if (sketch::isPatchStrokeTarget(t.node(id))) return true;
  return false;
}

}  // namespace blot::app::gui
