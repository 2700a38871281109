// Edit transactions on a BlobTree. Every edit (add, remove, reparent, wrap, set a parameter,
// colour, name or transform) is validated first — a rejected edit throws blot::Error and
// changes nothing — then applied as a transaction that records the affected nodes before and
// after. Each returns the world-space box whose field changed (the union of the affected
// subtree's world bounds before and after), which caches and the incremental mesher
// invalidate. Transactions form the undo/redo history; several edits can be grouped into one
// undoable step.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "blot/blobtree/node.h"

namespace blot::blobtree {

struct EditResult {
  Box3 dirty;            // world-space box whose field changed (may be empty)
  NodeId id = kNoNode;   // the node created or edited, when there is one
};

class EditHistory {
 public:
  static constexpr std::size_t kEnd = std::numeric_limits<std::size_t>::max();

  // Edits `tree` in place; the tree must outlive the history.
  explicit EditHistory(Tree& tree) : tree_(tree) {}

  const Tree& tree() const { return tree_; }

  // Adds a primitive under `parent` (an operator, or a warp without a child) at `index`.
  // With an empty tree, parent must be kNoNode and the node becomes the root. A node with
  // id 0 gets a fresh id; an explicit id must be unused. Operators and warps are inserted
  // with wrap(), so that no operator is ever childless.
  EditResult add(NodeId parent, Node node, std::size_t index = kEnd);
  // Inserts the operator or warp `op` (no children) above `target`, in target's place.
  EditResult wrap(NodeId target, Node op);
  // Removes a subtree. An operator left without children is removed too (and so on up);
  // removing the root empties the tree.
  EditResult remove(NodeId id);
  // Moves a subtree under another operator (not into itself).
  EditResult reparent(NodeId id, NodeId newParent, std::size_t index = kEnd);
  // Sets one parameter by its scene-file key (see paramSpecs()).
  EditResult setParam(NodeId id, std::string_view key, const ParamValue& value);
  EditResult setColor(NodeId id, std::optional<Color> color);
  EditResult setName(NodeId id, std::string name);
  EditResult setTransform(NodeId id, std::optional<Transform> t);

  // Groups the edits until endGroup() into one undoable step (nestable). endGroup() returns
  // the union of their dirty boxes; cancelGroup() undoes them and forgets them.
  void beginGroup(std::string label = {});
  EditResult endGroup();
  void cancelGroup();

  bool canUndo() const { return !undo_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  std::size_t undoCount() const { return undo_.size(); }
  std::size_t redoCount() const { return redo_.size(); }
  // Throws blot::Error when there is nothing to undo/redo.
  EditResult undo() { return step(false); }
  EditResult redo() { return step(true); }
  void clear() { undo_.clear(), redo_.clear(); }

 private:
  struct Change {
    NodeId id;
    std::optional<Node> before, after;
  };
  struct Transaction {
    std::string label;
    std::vector<Change> changes;
    NodeId rootBefore = kNoNode, rootAfter = kNoNode;
    Box3 dirty;
  };

  // Rolls back the open transaction if an edit fails half-way (defence in depth: edits
  // validate before they change anything). Inside a group this abandons the whole group.
  struct Guard {
    EditHistory& h;
    int exceptions;
    explicit Guard(EditHistory& hist);
    ~Guard();
  };
  void abortCurrent();
  void open(const char* label);
  // Replaces a node's record (same id, same children) as one transaction; the dirty box is
  // its world bounds before and after when `fieldChanges`.
  EditResult replace(const char* label, Node n, bool fieldChanges);
  EditResult close(EditResult r);
  void touch(NodeId id);  // snapshot a node before it changes (first time per transaction)
  // Unlinks id from its parent, collapsing childless operators; extends `dirty`.
  void detach(NodeId id, Box3& dirty);
  // Links id under parent at index; extends `dirty`.
  void attach(NodeId id, NodeId parent, std::size_t index, Box3& dirty);
  // Children of an intersection, or the first child of a difference, shape the whole
  // operator: a change of its children list dirties the operator's whole box.
  void structureDirty(NodeId parent, Box3& dirty) const;
  void apply(const Transaction& t, bool forward);
  EditResult step(bool forward);  // undo (false) or redo (true)

  Tree& tree_;
  std::vector<Transaction> undo_, redo_;
  std::optional<Transaction> current_;
  int groupDepth_ = 0;
};

}  // namespace blot::blobtree
