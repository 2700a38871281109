// Drawing on the surface: an open stroke drawn mostly over the model goes to the sketcher as a
// surface stroke (sketch/src/surface_stroke.cpp) with the brush chosen in View > Surface brush:
// a tube blended on, a groove cut in, a row of beads or a ribbon.
#include "blot/view/view.h"
#include "modeler.h"

namespace blot::app::gui {

bool Modeler::surfaceTube(const std::vector<sketch::StrokeSample>& samples) {
  if (doc_.tree().empty() || samples.size() < 2) return false;
  // Mostly over the model, as the sketcher's surface action asks (here, so that a stroke off
  // the model falls through to the other open-stroke meanings).
  const view::ViewRays rays(view());
  std::vector<view::Ray> under;
  for (const sketch::StrokeSample& q : sketch::surfaceStrokeSamples(samples)) under.push_back(rays.ray(q.x, q.y));
  std::size_t hits = 0;
  for (const view::TraceHit& h : surface().cast(under)) hits += h.hit;
  if (!sketch::surfaceStrokeOnModel(hits, under.size())) return false;
  pending_ = samples;
  fire(sketch::Action::Surface);
  return true;
}

}  // namespace blot::app::gui
