// The tree panel (Dear ImGui): the BlobTree as an outline, node kind, name and id, every
// node selectable; below it the selected node's name, colour and parameters (from the
// tree's ParamSpec table), edited through EditHistory transactions — one undoable step per
// drag or typed value — and reported as UI actions so sessions record them.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "document.h"
#include "session.h"

namespace blot::app::gui {

class TreePanel {
 public:
  // Draws the panel in the current ImGui window. `record` receives each finished edit and
  // selection as a UI action; `status` receives error messages.
  void draw(Document& doc, const std::function<void(const UiAction&)>& record,
            const std::function<void(const std::string&)>& status);

  NodeId selected() const { return selected_; }
  void select(NodeId id) { selected_ = id, detail_.reset(); }
  // The relief detail selected (a row under its relief; the relief is then the selected
  // node), while the tree still has it.
  std::optional<blobtree::ReliefDetailRef> detail(const blobtree::Tree& tree) const;
  void selectDetail(const blobtree::ReliefDetailRef& d) { selected_ = d.relief, detail_ = d; }

 private:
  void drawNode(const Document& doc, NodeId id, const std::function<void(const UiAction&)>& record);
  // The selected detail's value and width, and its Delete button.
  void drawDetail(Document& doc, const blobtree::ReliefDetailRef& d, const std::function<void(const UiAction&)>& record,
                  const std::function<void(const std::string&)>& status);
  void drawParams(Document& doc, const std::function<void(const UiAction&)>& record,
                  const std::function<void(const std::string&)>& status);

  // A widget's live edit: the edits made while it is held are one undo group, and the action
  // is recorded once, with the final value, when it is let go. Call right after the widget.
  void liveEdit(Document& doc, const char* label, const std::function<blobtree::EditResult()>& edit,
                const std::function<UiAction()>& action, bool changed, const std::function<void(const UiAction&)>& record,
                const std::function<void(const std::string&)>& status);

  NodeId selected_ = blobtree::kNoNode;
  std::optional<blobtree::ReliefDetailRef> detail_;
  bool groupOpen_ = false;   // a drag's edits are one undo group
  std::string nameBuffer_;
  NodeId nameFor_ = blobtree::kNoNode;
};

// Applies a set-param / set-name / set-color / set-detail / delete-detail action to the
// document as one transaction.
// Throws blot::Error (the document is then unchanged).
void applyEdit(Document& doc, const UiAction& a);

// The operator kinds whose type can be changed into one another: blend, union,
// intersection, difference, Ricci blend, bounded blend.
bool isChangeableOperator(blobtree::NodeType t);
const std::vector<blobtree::NodeType>& changeableOperators();

// Changes operator `id` into one of `type` as one undoable step (the set-type action): the
// same children in the same order, name, colour and transform. The EditHistory has no
// in-place type change, so the node is replaced and gets a new id, which is returned (`id`
// itself when the type is already `type`). A Ricci blend made from a plain blend starts at
// n = 1, which is the plain blend's field exactly. Throws blot::Error and changes nothing
// when `id` is unknown or not such an operator.
NodeId changeType(Document& doc, NodeId id, blobtree::NodeType type);

}  // namespace blot::app::gui
