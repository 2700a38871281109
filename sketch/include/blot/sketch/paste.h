// Sketch reuse (RegionSketch, Liu, Hou, Hao & Qin, §5: "sketch reuse"): a copy of a part, placed elsewhere in the model
// and as editable as the original. The app's Edit > Copy and Paste, and the sessions' copy and
// paste actions, come here.
#pragma once

#include "blot/blobtree/edit.h"
#include "blot/view/view.h"

namespace blot::sketch {

struct PasteResult {
  blobtree::NodeId copy = blobtree::kNoNode;  // the copy's top node
  blobtree::Vec3 offset{0, 0, 0};             // how far it lies from the original
  bool onSurface = false;                     // placed on the surface under the pointer
  blobtree::Box3 dirty;                       // the world box whose field changed
};

// Copies the subtree of node `source` of tree `from` (the model itself, or a copy kept while
// the original may change or go: a clipboard) with new ids (the top node's name gets
// " copy"), unites it
// with the model and moves it so that the centre of the original's bounds lands under window
// point `px`: on the model's surface there, else on the view plane through that centre. A
// primitive moves its own coordinates (a sketch plane's origin, a tube's points, a patch's
// net), so it stays in world space and can be oversketched and detailed like the original;
// an operator or warp gets the move as its transform. One undo step. Throws blot::Error, the
// tree unchanged, for a node `from` lacks.
PasteResult pasteCopy(blobtree::EditHistory& history, const view::ViewRays& rays, const blobtree::Tree& from,
                      blobtree::NodeId source, const blobtree::Vec2& px);

}  // namespace blot::sketch
