// Drawing on the surface (issue 7): an open stroke drawn over the model becomes a polyline
// tube through the points where the stroke's view rays meet the surface, blended onto the
// model (ShapeShop's surface-drawn features, Schmidt et al., SBIM 2005, §4; the tube is
// the primitive of the 3D strokes, blot strokes3d). Its radius is a parameter in the tree
// panel.
#include <cmath>

#include "blot/blobtree/error.h"
#include "blot/blobtree/program.h"
#include "blot/view/view.h"
#include "modeler.h"

namespace blot::app::gui {

namespace {

constexpr double kSpacingPx = 6;      // one ray every 6 px of the stroke
constexpr double kTubeRadiusPx = 6;   // the tube's radius, in pixels where it is drawn

}  // namespace

bool Modeler::surfaceTube(const std::vector<sketch::StrokeSample>& samples) {
  if (doc_.tree().empty() || samples.size() < 2) return false;
  const view::ViewRays rays(view());
  // 1. The centre line: the surface point under every 6 px of the stroke (the sketcher's
  //    placement rays). A stroke that is mostly off the model is not a surface stroke.
  std::vector<view::Ray> under;
  P2 last{1e300, 1e300};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const P2 q{samples[i].x, samples[i].y};
    if (i + 1 < samples.size() && distance(q, last) < kSpacingPx) continue;
    last = q;
    under.push_back(rays.ray(q.x, q.y));
  }
  std::vector<Vec3> line;
  for (const view::TraceHit& h : surface().cast(under))
    if (h.hit && (line.empty() || blobtree::length(h.point - line.back()) > 1e-9)) line.push_back(h.point);
  if (line.size() < 2 || 2 * line.size() < under.size()) return false;
  // 2. The tube: a polyline primitive whose surface is 6 px from the centre line, at the
  //    depth of the stroke's middle (the support radius is the iso radius scaled up).
  blobtree::Node tube = blobtree::makeNode(blobtree::NodeType::Polyline);
  tube.points = line;
  tube.radius = kTubeRadiusPx * rays.pixelSize(line[line.size() / 2]) / blobtree::kernelIsoRadius(tube.kernel);
  tube.name = "surface stroke " + std::to_string(strokeIndex_ + 1);
  // 3. Blended onto the model: into the root when it is a blend of its own, else the root is
  //    wrapped in a new blend. One undoable step.
  blobtree::EditHistory& h = doc_.history();
  h.beginGroup("surface stroke");
  NodeId id = blobtree::kNoNode;
  try {
    const blobtree::Node& root = doc_.tree().node(doc_.tree().root());
    NodeId parent = root.id;
    if (root.type != blobtree::NodeType::Blend || root.transform)
      parent = h.wrap(root.id, blobtree::makeNode(blobtree::NodeType::Blend)).id;
    id = h.add(parent, std::move(tube)).id;
    doc_.changed(h.endGroup().dirty);
  } catch (const Error& e) {
    h.cancelGroup();
    report(std::string("surface stroke: ") + e.what());
    return true;
  }
  ++strokeIndex_;
  tree_.select(id);
  handleHiddenFor_ = id;  // as for sketched shapes: no handle under the next stroke
  setStatus("Surface stroke: a tube #" + std::to_string(id) + " blended onto the model (its radius is in the panel).");
  return true;
}

}  // namespace blot::app::gui
