// The tree panel (Dear ImGui): the BlobTree as an outline, node kind, name and id, every
// node selectable; below it the selected node's name, colour and parameters (from the
// tree's ParamSpec table), edited through EditHistory transactions — one undoable step per
// drag or typed value — and reported as UI actions so sessions record them.
#pragma once

#include <functional>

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
  void select(NodeId id) { selected_ = id; }

 private:
  void drawNode(const Document& doc, NodeId id, const std::function<void(const UiAction&)>& record);
  void drawParams(Document& doc, const std::function<void(const UiAction&)>& record,
                  const std::function<void(const std::string&)>& status);

  NodeId selected_ = blobtree::kNoNode;
  bool groupOpen_ = false;   // a drag's edits are one undo group
  std::string nameBuffer_;
  NodeId nameFor_ = blobtree::kNoNode;
};

// Applies a set-param / set-name / set-color action to the document as one transaction.
// Throws blot::Error (the document is then unchanged).
void applyEdit(Document& doc, const UiAction& a);

}  // namespace blot::app::gui
