// Drawing on the surface: an open stroke drawn mostly over the model goes to the sketcher as a
// surface stroke (sketch/src/surface_stroke.cpp) with the brush chosen in View > Surface brush:
// a tube blended on, a groove cut in, a row of beads or a ribbon.
#include <cmath>

#include "blot/view/view.h"
#include "modeler.h"

namespace blot::app::gui {

bool Modeler::surfaceTube(const std::vector<sketch::StrokeSample>& samples) {
  if (doc_.tree().empty() || samples.size() < 2) return false;
  // Mostly over the model: at least half of the rays through every 6 px of the stroke hit it
  // (the sketcher's own test; asked here so a stroke off the model falls through).
  const view::ViewRays rays(view());
  std::vector<view::Ray> under;
  P2 last{1e300, 1e300};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const P2 q{samples[i].x, samples[i].y};
    if (i + 1 < samples.size() && distance(q, last) < 6) continue;
    last = q;
    under.push_back(rays.ray(q.x, q.y));
  }
  std::size_t hits = 0;
  for (const view::TraceHit& h : surface().cast(under)) hits += h.hit;
  if (hits < 2 || 2 * hits < under.size()) return false;
  pending_ = samples;
  fire(sketch::Action::Surface);
  return true;
}

}  // namespace blot::app::gui
