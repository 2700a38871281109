// The details of a relief (relief.h) one by one: each soft bump, hard bump, crease, refine
// and align curve is an entry of one of the node's five detail lists, addressed by the list's scene key
// and its index there. The modeler's tree panel lists them, its parameter bars edit them, and
// sessions name them this way. Every edit is one EditHistory step on the relief's list, so
// the relief re-solves on the factorisation kept for its boundary (details never change it).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "blot/blobtree/edit.h"
#include "blot/blobtree/node.h"

namespace blot::blobtree {

struct ReliefDetailRef {
  NodeId relief = kNoNode;
  std::string list;       // soft_bumps, hard_bumps, feature_lines, refine or align
  std::size_t index = 0;  // in that list
  bool operator==(const ReliefDetailRef&) const = default;
};

// The five detail lists, in the order they are shown.
const std::vector<std::string>& reliefDetailLists();
bool isReliefDetailList(std::string_view list);
// The scene keys of a list's entries: its signed value ("f", "q", "p"; none for refine) and
// its width ("band", "gamma"; none for soft bumps, refine and align). Empty when there is none.
std::string_view detailValueKey(std::string_view list);
std::string_view detailWidthKey(std::string_view list);
// A node's detail list by its key (throws blot::Error for another key).
const ReliefFeatures& reliefDetails(const Node& n, std::string_view list);
// "soft bump 1", "crease 3", ...: the detail's name for people (1-based).
std::string detailLabel(const ReliefDetailRef& d);

// The detail itself. Throws blot::Error naming it when the node is not a relief of the tree,
// the list is not a detail list, or the index is past its end.
const ReliefFeature& reliefDetail(const Tree& tree, const ReliefDetailRef& d);
// Sets the detail's value or width (`key` one of the list's two keys above), as one undoable
// edit. Throws blot::Error and changes nothing for an unknown key or a value out of its range
// (value in [-100, 100], width in (0, 1]).
EditResult setReliefDetail(EditHistory& history, const ReliefDetailRef& d, std::string_view key, double value);
// Removes the detail (the later ones in its list move up by one), as one undoable edit.
EditResult removeReliefDetail(EditHistory& history, const ReliefDetailRef& d);

// S, a relief's unit of size: half the larger side of its boundary curve's box (relief.h).
double reliefSize(const Node& n);
// After a relief's boundary changed its size S from `oldSize` (an align, an oversketch), the
// parameters given in units of S — the laplacian, the bumps' f and q (Laplacians, ∝ S), the
// bands, creases' gamma and the thickness (lengths, ∝ 1 / S) — rescaled so that every detail
// keeps its shape in world units; lengths stay within (0, 1] and Laplacians within
// [-100, 100]. Creases' p (a slope change) and refine and align heights (world units) keep.
void keepReliefDetailsInWorldUnits(Node& n, double oldSize);
// Sets relief `id`'s boundary curve with its size-relative parameters rescaled as above, as
// one undoable step (a group of edits). Throws blot::Error and changes nothing for a curve the
// relief cannot take.
EditResult setReliefCurve(EditHistory& history, NodeId id, const Contours& curve);

}  // namespace blot::blobtree
