// Surface strokes (ShapeShop, Schmidt, Wyvill, Sousa & Jorge, SBIM 2005, §4: "any BlobTree
// primitive can be used to add surface detail"): an open stroke drawn over the model lays a
// brush along the surface under it. The centre line is where the rays through every 6 px of
// the stroke meet the model; the brush decides what follows it:
//   tube    a polyline tube blended onto the model (the 3D strokes' primitive),
//   groove  the same tube subtracted from the model: an engraved crease,
//   beads   point blobs every three radii along it, blended on (beads, rivets),
//   ribbon  flat discs lying on the surface (their normals the surface's), blended on: a
//           stripe.
// A pen's pressure per sample (stroke files' [x, y, t, pressure]) sets the local radius:
// 2 p times the stroke's radius (the radius at p = 0.5), at least a tenth of it.
#include <algorithm>
#include <cmath>

#include "blot/blobtree/error.h"
#include "blot/blobtree/program.h"
#include "blot/sketch/sketcher.h"
#include "blot/view/surface_query.h"
#include "join_under.h"

namespace blot::sketch {

namespace {

using blobtree::Node;
using blobtree::NodeId;
using blobtree::NodeType;
using blobtree::Vec3;

constexpr double kSpacingPx = 6;     // one ray every 6 px of the stroke
constexpr double kTubeRadiusPx = 6;  // the brush's radius, in pixels where it is drawn

// A sample's radius factor from its pressure (1 without one).
double pressureScale(double p) { return p < 0 ? 1.0 : std::max(0.1, 2 * std::clamp(p, 0.0, 1.0)); }

}  // namespace

std::vector<StrokeSample> surfaceStrokeSamples(const std::vector<StrokeSample>& points) {
  std::vector<StrokeSample> out;
  double lx = 1e300, ly = 1e300;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const StrokeSample& q = points[i];
    if (i + 1 < points.size() && std::hypot(q.x - lx, q.y - ly) < kSpacingPx) continue;
    lx = q.x, ly = q.y;
    out.push_back(q);
  }
  return out;
}

SketchResult Sketcher::surfaceStroke(const SketchStroke& s, std::size_t index) {
  const blobtree::Tree& tree = history_.tree();
  if (tree.empty()) throw Error("a surface stroke is drawn over the model, and the model is empty");
  // 1. The centre line: the surface point under every 6 px of the stroke, with its normal
  //    and the sample's pressure.
  std::vector<Ray> rays;
  std::vector<double> pressure;
  for (const StrokeSample& q : surfaceStrokeSamples(s.points)) {
    rays.push_back(rays_.ray(q.x, q.y));
    pressure.push_back(q.pressure);
  }
  const view::SurfaceQuery surface(tree);
  std::vector<Vec3> line, normals;
  std::vector<double> scale;
  const std::vector<view::TraceHit> hits = surface.cast(rays, true);
  for (std::size_t i = 0; i < hits.size(); ++i)
    if (hits[i].hit && (line.empty() || blobtree::length(hits[i].point - line.back()) > 1e-9)) {
      line.push_back(hits[i].point);
      normals.push_back(hits[i].normal);
      scale.push_back(pressureScale(pressure[i]));
    }
  if (!surfaceStrokeOnModel(line.size(), rays.size()))
    throw Error("a surface stroke is drawn over the model, and this one is mostly off it");
  // 2. The brush's radius: 6 px at the depth of the line's middle (the support radius is the
  //    iso radius scaled up), or the stroke's own.
  const Brush brush = s.brush.value_or(Brush::Tube);
  Node proto = blobtree::makeNode(NodeType::Polyline);
  const double iso = blobtree::kernelIsoRadius(proto.kernel);
  const double r = s.radius.value_or(kTubeRadiusPx * rays_.pixelSize(line[line.size() / 2]) / iso);
  const std::string name = s.name.empty() ? "surface stroke " + std::to_string(index + 1) : s.name;
  const NodeId root = tree.root();
  SketchResult result;
  if (brush == Brush::Tube || brush == Brush::Groove) {
    Node tube = proto;
    tube.points = line;
    tube.radius = r;
    if (std::any_of(scale.begin(), scale.end(), [](double k) { return k != 1; }))
      for (double k : scale) tube.radii.push_back(r * k);
    tube.name = name;
    tube.color = s.color;
    // Blended on, or cut in (the groove is subtracted from the whole model).
    result.primitive = detail::joinUnder(history_, root, brush == Brush::Tube ? NodeType::Blend : NodeType::Difference,
                                         std::move(tube));
  } else {
    // 3. Beads every three radii of arc length, or ribbon discs every radius, under one
    //    union (the group the stroke made) blended onto the model.
    const double step = brush == Brush::Beads ? 3 * r : r;
    std::vector<Node> parts;
    double carry = 0;
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const double seg = blobtree::length(line[i + 1] - line[i]);
      for (double u = carry; u < seg; u += step) {
        const double w = seg > 0 ? u / seg : 0;
        const Vec3 c = line[i] + (line[i + 1] - line[i]) * w;
        const double k = scale[i] + (scale[i + 1] - scale[i]) * w;
        Node n = blobtree::makeNode(brush == Brush::Beads ? NodeType::Point : NodeType::Disc);
        n.center = c;
        n.color = s.color;
        if (brush == Brush::Beads) {
          n.radius = r * k;
        } else {
          // A disc lying on the surface: its normal the surface's, its rim the stripe's half
          // width, a thin shell round it.
          const Vec3 nn = normals[i] * (1 - w) + normals[i + 1] * w;
          n.normal = blobtree::length(nn) > 0 ? blobtree::normalize(nn) : Vec3{0, 0, 1};
          n.disc_radius = 1.5 * r * k;
          n.radius = 0.5 * r * k;
        }
        parts.push_back(std::move(n));
      }
      carry = std::fmod(carry - seg, step);
      if (carry < 0) carry += step;
    }
    if (parts.empty()) throw Error("the surface stroke is shorter than one bead");
    Node group = blobtree::makeNode(NodeType::Union);
    group.name = name;
    // The first part blended onto the model, wrapped in the group's union, then the rest.
    const NodeId first = detail::joinUnder(history_, root, NodeType::Blend, parts.front());
    const NodeId g = history_.wrap(first, std::move(group)).id;
    for (std::size_t i = 1; i < parts.size(); ++i) history_.add(g, parts[i]);
    result.primitive = g;
  }
  result.overSurface = true;
  return result;
}

}  // namespace blot::sketch
