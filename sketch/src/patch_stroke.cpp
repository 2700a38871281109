// patch-stroke strokes: 3D strokes drawn in a view (seed 001, "From Sketches to 3D Models",
// §4-5), on the model's surface or on a drawing board (RegionSketch's, seed 000 §5). Each
// stroke votes, sample by sample, for the unmoved patch or tube whose field reaches it (the
// buffer zone, about twice the tube's radius); it joins the one with most votes when it
// meets its zone at all (a stroke drawn across a tube meets it over a few samples), and the
// strokes are fitted into one patch (patch_fit.h) in its place; else it is a tube blended
// onto the model. The patch keeps its strokes, so every further stroke near it fits it again: the
// stroke file, the modeler and the undo history need no state beyond the tree.
#include <algorithm>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/error.h"
#include "blot/sketch/patch_fit.h"
#include "blot/sketch/sketcher.h"
#include "blot/view/surface_query.h"
#include "join_under.h"
#include "plane_frame.h"

namespace blot::sketch {

namespace {

using blobtree::Node;
using blobtree::NodeId;
using blobtree::NodeType;
using blobtree::Tree;
using blobtree::kNoNode;

constexpr const char* kTubeName = "patch stroke";  // a waiting tube's name when the stroke has none
constexpr double kTubeRadiusPx = 6;  // a new tube's radius where it is drawn (the modeler's surface tubes')
// A stroke joins the node whose buffer zone holds most of its samples, if it holds this many:
// a stroke drawn across a tube meets its zone over a few samples only, and that is a join.
constexpr std::size_t kMinVotes = 2;

// Where the rays first meet the surface, in order, repeated points dropped (misses left out).
std::vector<Vec3> surfacePoints(const Tree& tree, const std::vector<Ray>& rays) {
  std::vector<Vec3> out;
  for (const view::TraceHit& h : view::SurfaceQuery(tree).cast(rays))
    if (h.hit && (out.empty() || blobtree::length(h.point - out.back()) > 1e-9)) out.push_back(h.point);
  return out;
}

}  // namespace

SketchResult Sketcher::patchStroke(const SketchStroke& s, const FilteredStroke& f) {
  const Tree& tree = history_.tree();
  SketchResult result;
  // 1. The stroke in 3D: where its rays meet the drawing board, or the model's surface.
  std::vector<Ray> rays;
  for (const auto& p : f.points) rays.push_back(rays_.ray(p.x, -p.y));
  std::vector<Vec3> line;
  if (s.board) {
    const detail::PlaneFrame board = detail::boardFrame(*s.board, rays_);
    for (const auto& p : f.points) {
      const auto w = detail::hitPlane(rays_, {p.x, -p.y}, board);
      if (!w) throw Error("the stroke runs off the drawing board (behind the camera)");
      line.push_back(*w);
    }
  } else {
    if (tree.empty()) throw Error("a patch stroke is drawn on the model's surface or on a drawing board, and there is neither");
    line = surfacePoints(tree, rays);
    if (line.size() < 2 || 2 * line.size() < rays.size())
      throw Error("a patch stroke is drawn on the model's surface or on a drawing board; this one is mostly off the "
                  "model (place a drawing board to draw in the air)");
    result.overSurface = true;
  }
  // 2. The vote: every patch stroke target still where it was drawn.
  NodeId best = kNoNode;
  std::size_t bestVotes = 0;
  if (!tree.empty())
    for (NodeId id : tree.subtree(tree.root())) {
      const Node& n = tree.node(id);
      if (!isPatchStrokeTarget(n) || !detail::inWorldFrame(tree, id)) continue;
      const std::size_t v = detail::pointsInReach(n, line);
      if (v > bestVotes) best = id, bestVotes = v;
    }
  // 3. Joined: the patch's or the tube's strokes and this one fitted into a patch, which takes
  //    the place of the old node (its name and colour kept).
  std::string why;
  if (best != kNoNode && bestVotes >= kMinVotes) {
    // On the surface, the rays that met the tube or patch being joined are cast again past
    // it, so the strokes lie on the model beneath and not on each other.
    if (!s.board) {
      Tree without = tree;
      blobtree::EditHistory h(without);
      h.remove(best);
      if (!without.empty()) {
        std::vector<Vec3> again = surfacePoints(without, rays);
        if (2 * again.size() >= rays.size() && again.size() >= 2) line = std::move(again);
      }
    }
    const Node& b = tree.node(best);
    std::vector<std::vector<Vec3>> strokes;
    double thickness, radius;
    if (b.type == NodeType::Patch) {
      strokes = b.strokes, thickness = b.thickness, radius = b.radius;
    } else {
      // A tube of support radius R shows its surface at t0 R: the shell is that thick.
      strokes = {b.points}, thickness = 2 * blobtree::kernelIsoRadius(b.kernel) * blobtree::polylineRadius(b, 0), radius = b.radius;
    }
    strokes.push_back(line);
    // The buffer: twice the strokes' radius, as blot strokes3d's default.
    if (const auto fit = fitPatch(strokes, shellFitOptions(thickness, radius, thickness, b.kernel), &why)) {
      Node patch = patchNode(*fit, thickness, radius);
      // A tube's own name (a patch stroke's "name") names the patch; the default does not.
      patch.name = b.type == NodeType::Patch || (!b.name.empty() && b.name != kTubeName) ? b.name : "surface patch";
      patch.color = b.color ? b.color : s.color;
      const NodeId parent = tree.parentOf(best);
      std::size_t index = 0;
      if (parent != kNoNode) {
        const auto& kids = tree.node(parent).children;
        index = std::size_t(std::find(kids.begin(), kids.end(), best) - kids.begin());
      }
      // Added before the old node goes, so that its operator keeps a child throughout.
      if (parent == kNoNode) {
        history_.remove(best);
        result.primitive = history_.add(kNoNode, std::move(patch)).id;
      } else {
        result.primitive = history_.add(parent, std::move(patch), index).id;
        history_.remove(best);
      }
      result.note = "fitted with " + std::to_string(strokes.size() - 1) + " earlier stroke" +
                    (strokes.size() == 2 ? "" : "s") + " into a patch";
      return result;
    }
  }
  // 4. Elsewhere (or with no surface to fit yet): a tube of 6 px where it is drawn, blended
  //    onto the model, for the next stroke to join.
  Node tube = blobtree::makeNode(NodeType::Polyline);
  tube.points = line;
  tube.radius = s.radius.value_or(kTubeRadiusPx * rays_.pixelSize(line[line.size() / 2]) /
                                  blobtree::kernelIsoRadius(tube.kernel));
  tube.name = s.name.empty() ? kTubeName : s.name;
  tube.color = s.color;
  result.primitive = detail::joinUnder(history_, tree.empty() ? kNoNode : tree.root(), NodeType::Blend, std::move(tube));
  result.note = why.empty() ? "a tube: the next stroke across it makes a patch" : "a tube (" + why + ")";
  return result;
}

}  // namespace blot::sketch
