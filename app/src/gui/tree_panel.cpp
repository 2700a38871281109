#include "tree_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <string_view>
#include <cmath>
#include <limits>

#include "blot/blobtree/error.h"

namespace blot::app::gui {

using blobtree::Node;
using blobtree::NodeType;
using blobtree::ParamKind;
using blobtree::ParamSpec;
using blobtree::ParamValue;
using blobtree::Vec3;

namespace {

json::Value vecJson(const Vec3& v) {
  json::Value a = json::Value::makeArray();
  for (int i = 0; i < 3; ++i) a.push(json::Value::makeNumber(v[i]));
  return a;
}

Vec3 vecOf(const json::Value& v) { return {v.array[0].number, v.array[1].number, v.array[2].number}; }

std::string nodeLabel(const Node& n) {
  std::string s(blobtree::nodeTypeName(n.type));
  if (!n.name.empty()) s += "  \"" + n.name + "\"";
  return s + "  #" + std::to_string(n.id);
}

}  // namespace

void applyEdit(Document& doc, const UiAction& a) {
  const Node& n = doc.tree().node(a.node);  // throws for an unknown id
  blobtree::EditResult r;
  if (a.action == "set-detail") {
    r = blobtree::setReliefDetail(doc.history(), a.detail, a.text, a.value.number);
  } else if (a.action == "delete-detail") {
    r = blobtree::removeReliefDetail(doc.history(), a.detail);
  } else if (a.action == "set-name") {
    r = doc.history().setName(a.node, a.text);
  } else if (a.action == "set-color") {
    r = doc.history().setColor(a.node, vecOf(a.value));
  } else {
    const ParamSpec* spec = blobtree::findParam(n.type, a.text);
    if (!spec) throw Error("a " + std::string(blobtree::nodeTypeName(n.type)) + " has no parameter \"" + a.text + "\"");
    if (spec->kind == ParamKind::Number && a.value.type == json::Type::Number)
      r = doc.history().setParam(a.node, a.text, ParamValue{a.value.number});
    else if (spec->kind == ParamKind::Vector && a.value.type == json::Type::Array)
      r = doc.history().setParam(a.node, a.text, ParamValue{vecOf(a.value)});
    else
      throw Error("parameter \"" + a.text + "\" takes " + (spec->kind == ParamKind::Number ? "a number" : "[x, y, z]"));
  }
  doc.changed(r.dirty);
}

const std::vector<NodeType>& changeableOperators() {
  static const std::vector<NodeType> k = {NodeType::Blend,      NodeType::Union, NodeType::Intersection,
                                          NodeType::Difference, NodeType::Ricci, NodeType::BoundedBlend};
  return k;
}

bool isChangeableOperator(NodeType t) {
  const auto& k = changeableOperators();
  return std::find(k.begin(), k.end(), t) != k.end();
}

NodeId changeType(Document& doc, NodeId id, NodeType type) {
  // Validate everything before changing anything.
  const Node old = doc.tree().node(id);  // a copy; throws for an unknown id
  auto names = [] {
    std::string s;
    for (NodeType t : changeableOperators()) s += (s.empty() ? "" : ", ") + std::string(blobtree::nodeTypeName(t));
    return s;
  };
  if (!isChangeableOperator(old.type))
    throw Error("#" + std::to_string(id) + " is a " + std::string(blobtree::nodeTypeName(old.type)) +
                ": only the type of an operator (" + names() + ") can be changed");
  if (!isChangeableOperator(type))
    throw Error("an operator can become one of " + names() + ", not a " + std::string(blobtree::nodeTypeName(type)));
  if (old.type == type) return id;
  // 1. The new operator keeps the old one's name, colour and transform; a Ricci blend made
  //    from a plain blend starts at n = 1 ((sum f^1)^1 is the plain blend's sum).
  Node op = blobtree::makeNode(type);
  op.name = old.name, op.color = old.color, op.transform = old.transform;
  if (type == NodeType::Ricci && old.type == NodeType::Blend) op.n = 1;
  blobtree::EditHistory& h = doc.history();
  h.beginGroup("change type");
  try {
    // 2. A stand-in child (a tiny point at the old operator's centre) keeps the old operator
    //    from collapsing while its children leave it (EditHistory removes childless operators).
    Node keep = blobtree::makeNode(NodeType::Point);
    const Box3 lb = doc.tree().localBounds(id);
    if (!lb.isEmpty()) keep.center = (lb.lo + lb.hi) * 0.5;
    keep.radius = 1e-6;
    h.add(id, keep);
    // 3. The new operator goes above the old one, in its place.
    const NodeId nid = h.wrap(id, op).id;
    // 4. The children move across in their order, before the old node.
    for (std::size_t i = 0; i < old.children.size(); ++i) h.reparent(old.children[i], nid, i);
    // 5. The old node goes, with the stand-in; the new one has the children.
    h.remove(id);
    doc.changed(h.endGroup().dirty);
    return nid;
  } catch (const Error&) {
    // A failed edit may have abandoned the group already (EditHistory's guard); else undo
    // what the group did.
    try {
      h.cancelGroup();
    } catch (const Error&) {
    }
    throw;
  }
}

std::optional<blobtree::ReliefDetailRef> TreePanel::detail(const blobtree::Tree& tree) const {
  if (!detail_ || detail_->relief != selected_) return std::nullopt;
  try {
    blobtree::reliefDetail(tree, *detail_);
    return detail_;
  } catch (const Error&) {
    return std::nullopt;  // undone, deleted, or the relief gone
  }
}

void TreePanel::draw(Document& doc, const std::function<void(const UiAction&)>& record,
                     const std::function<void(const std::string&)>& status) {
  const blobtree::Tree& t = doc.tree();
  if (selected_ != blobtree::kNoNode && !t.contains(selected_)) selected_ = blobtree::kNoNode;
  ImGui::Text("%zu nodes, depth %d", t.size(), t.empty() ? 0 : t.depth());
  ImGui::Separator();
  // 1. The outline (it takes the upper part; the parameters the rest).
  ImGui::BeginChild("outline", ImVec2(0, ImGui::GetContentRegionAvail().y * 0.5f), false);
  if (t.empty()) ImGui::TextDisabled("empty: draw a closed contour");
  else drawNode(doc, t.root(), record);
  ImGui::EndChild();
  ImGui::Separator();
  // 2. The selected node.
  ImGui::BeginChild("params", ImVec2(0, 0), false);
  ImGui::PushItemWidth(-64);  // room for the labels
  if (selected_ == blobtree::kNoNode) ImGui::TextWrapped("Select a node to see its parameters.");
  else drawParams(doc, record, status);
  ImGui::PopItemWidth();
  ImGui::EndChild();
}

void TreePanel::drawNode(const Document& doc, NodeId id, const std::function<void(const UiAction&)>& record) {
  const Node& n = doc.tree().node(id);
  ImGuiTreeNodeFlags flags = ImGuiTreeNodeFlags_OpenOnArrow | ImGuiTreeNodeFlags_DefaultOpen |
                             ImGuiTreeNodeFlags_SpanAvailWidth | ImGuiTreeNodeFlags_FramePadding;
  // A relief's details are rows under it.
  std::vector<blobtree::ReliefDetailRef> details;
  if (n.type == NodeType::Relief)
    for (const std::string& list : blobtree::reliefDetailLists()) {
      const std::size_t count = blobtree::reliefDetails(n, list).size();
      for (std::size_t i = 0; i < count; ++i) details.push_back({id, list, i});
    }
  if (n.children.empty() && details.empty()) flags |= ImGuiTreeNodeFlags_Leaf | ImGuiTreeNodeFlags_NoTreePushOnOpen;
  const std::optional<blobtree::ReliefDetailRef> chosen = detail(doc.tree());
  if (id == selected_ && !chosen) flags |= ImGuiTreeNodeFlags_Selected;
  ImGui::PushID(static_cast<int>(id));
  const bool open = ImGui::TreeNodeEx("node", flags, "%s", nodeLabel(n).c_str());
  if (ImGui::IsItemClicked() && !ImGui::IsItemToggledOpen()) {
    selected_ = id;
    UiAction a;
    a.action = "select", a.node = id;
    record(a);
  }
  if (open && !details.empty()) {
    for (const blobtree::ReliefDetailRef& d : details) {
      const blobtree::ReliefFeature& f = blobtree::reliefDetail(doc.tree(), d);
      const std::string_view vk = blobtree::detailValueKey(d.list);
      std::string label = blobtree::detailLabel(d);
      if (!vk.empty()) label += "  " + std::string(vk) + " " + json::formatNumber(f.value);
      ImGuiTreeNodeFlags df = ImGuiTreeNodeFlags_Leaf | ImGuiTreeNodeFlags_NoTreePushOnOpen | ImGuiTreeNodeFlags_SpanAvailWidth |
                              ImGuiTreeNodeFlags_FramePadding;
      if (chosen && *chosen == d) df |= ImGuiTreeNodeFlags_Selected;
      ImGui::PushID((d.list + std::to_string(d.index)).c_str());
      ImGui::TreeNodeEx("detail", df, "%s", label.c_str());
      if (ImGui::IsItemClicked()) {
        selectDetail(d);
        UiAction a;
        a.action = "select-detail", a.node = id, a.detail = d;
        record(a);
      }
      ImGui::PopID();
    }
  }
  if (open && (!n.children.empty() || !details.empty())) {
    for (NodeId c : n.children) drawNode(doc, c, record);
    ImGui::TreePop();
  }
  ImGui::PopID();
}

void TreePanel::liveEdit(Document& doc, const char* label, const std::function<blobtree::EditResult()>& edit,
                         const std::function<UiAction()>& action, bool changed,
                         const std::function<void(const UiAction&)>& record,
                         const std::function<void(const std::string&)>& status) {
  if (ImGui::IsItemActivated() && !groupOpen_) doc.history().beginGroup(label), groupOpen_ = true;
  if (changed) {
    try {
      doc.changed(edit().dirty);
    } catch (const Error& e) {
      status(e.what());
      groupOpen_ = false;  // a failed edit abandons the group (EditHistory's guard)
    }
  }
  if (ImGui::IsItemDeactivated() && groupOpen_) {
    try {
      doc.history().endGroup();
    } catch (const Error&) {
    }
    groupOpen_ = false;
    if (ImGui::IsItemDeactivatedAfterEdit()) record(action());
  }
}

void TreePanel::drawDetail(Document& doc, const blobtree::ReliefDetailRef& d, const std::function<void(const UiAction&)>& record,
                           const std::function<void(const std::string&)>& status) {
  const blobtree::ReliefFeature f = blobtree::reliefDetail(doc.tree(), d);  // a copy
  ImGui::Text("%s, %zu points", blobtree::detailLabel(d).c_str(), f.points.size());
  // The value (signed: a bump or a dent, a ridge or a valley) and the width, each drag one
  // undo group, recorded once when let go.
  for (const std::string_view key : {blobtree::detailValueKey(d.list), blobtree::detailWidthKey(d.list)}) {
    if (key.empty()) continue;
    const bool isValue = key == blobtree::detailValueKey(d.list);
    double x = isValue ? f.value : f.width;
    const double lo = isValue ? -100 : 1e-3, hi = isValue ? 100 : 1;
    const std::string k(key);
    const bool ch = ImGui::DragScalar(k.c_str(), ImGuiDataType_Double, &x, isValue ? 0.01f : 0.001f, &lo, &hi, "%.4g",
                                      ImGuiSliderFlags_AlwaysClamp);
    liveEdit(doc, k.c_str(), [&] { return blobtree::setReliefDetail(doc.history(), d, k, x); },
             [&] {
               const blobtree::ReliefFeature& now = blobtree::reliefDetail(doc.tree(), d);
               UiAction a;
               a.action = "set-detail", a.node = d.relief, a.detail = d, a.text = k;
               a.value = json::Value::makeNumber(isValue ? now.value : now.width);
               return a;
             },
             ch, record, status);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(isValue ? "> 0 raises (a bump, a ridge), < 0 sinks (a dent, a valley)" : "the rim band or crease half-width, a fraction of the relief's size");
  }
  if (ImGui::Button("Delete detail")) {
    UiAction a;
    a.action = "delete-detail", a.node = d.relief, a.detail = d;
    try {
      applyEdit(doc, a);
      record(a);
      select(d.relief);
    } catch (const Error& e) {
      status(e.what());
    }
  }
}

void TreePanel::drawParams(Document& doc, const std::function<void(const UiAction&)>& record,
                           const std::function<void(const std::string&)>& status) {
  const Node n = doc.tree().node(selected_);  // a copy: edits below change the tree
  ImGui::Text("%s #%llu", std::string(blobtree::nodeTypeName(n.type)).c_str(), static_cast<unsigned long long>(n.id));
  if (const auto d = detail(doc.tree())) return drawDetail(doc, *d, record, status);
  // An operator's type: a combo of the operator kinds; a change is one undoable step and the
  // node is replaced (a new id), which the selection follows. A plain blend has no strength:
  // the button makes it a Ricci blend at n = 1 (the same shape), whose n is then edited.
  if (isChangeableOperator(n.type)) {
    auto setType = [&](NodeType to) {
      UiAction a;
      a.action = "set-type", a.node = n.id, a.text = std::string(blobtree::nodeTypeName(to));
      try {
        selected_ = changeType(doc, n.id, to);
        record(a);
      } catch (const Error& e) {
        status(e.what());
      }
    };
    const std::string current(blobtree::nodeTypeName(n.type));
    if (ImGui::BeginCombo("type", current.c_str())) {
      for (NodeType t : changeableOperators()) {
        const std::string name(blobtree::nodeTypeName(t));
        if (ImGui::Selectable(name.c_str(), t == n.type) && t != n.type) setType(t);
      }
      ImGui::EndCombo();
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("the operator: its children stay, in their order");
    if (n.type == NodeType::Blend && ImGui::Button("add a strength (Ricci blend)")) setType(NodeType::Ricci);
    if (doc.tree().node(selected_).type != n.type) return;  // replaced: the rest next frame
  }
  auto live = [&](const char* label, const std::function<blobtree::EditResult()>& edit, const std::function<UiAction()>& action,
                  bool changed) { liveEdit(doc, label, edit, action, changed, record, status); };
  // Name: committed with Enter or when the field loses focus.
  if (nameFor_ != n.id) nameBuffer_ = n.name, nameFor_ = n.id;
  if (ImGui::InputText("name", &nameBuffer_, ImGuiInputTextFlags_EnterReturnsTrue) || ImGui::IsItemDeactivatedAfterEdit()) {
    if (nameBuffer_ != n.name) {
      UiAction a;
      a.action = "set-name", a.node = n.id, a.text = nameBuffer_;
      try {
        applyEdit(doc, a);
        record(a);
      } catch (const Error& e) {
        status(e.what());
      }
    }
  }
  // Colour (inherited when unset).
  blobtree::Color c = n.color.value_or(blobtree::kDefaultColor);
  float col[3] = {float(c.x), float(c.y), float(c.z)};
  bool colChanged = ImGui::ColorEdit3("colour", col, ImGuiColorEditFlags_Float);
  const Vec3 newColor{col[0], col[1], col[2]};
  live("colour", [&] { return doc.history().setColor(n.id, newColor); },
       [&] {
         UiAction a;
         a.action = "set-color", a.node = n.id, a.value = vecJson(doc.tree().node(n.id).color.value_or(newColor));
         return a;
       },
       colChanged);
  // Parameters from the type's table: numbers and vectors are editable, the rest shown.
  for (const ParamSpec& spec : blobtree::paramSpecs(n.type)) {
    ParamValue v = blobtree::getParam(n, spec);
    ImGui::PushID(spec.key);
    // A patch's net size goes with its control points (a refit changes them together): shown.
    const bool netSize = n.type == blobtree::NodeType::Patch && spec.kind == ParamKind::Number &&
                         (std::string_view(spec.key) == "rows" || std::string_view(spec.key) == "cols");
    if (netSize) {
      ImGui::Text("%s: %g", spec.key, std::get<double>(v));
    } else if (spec.kind == ParamKind::Number) {
      double x = std::get<double>(v);
      double lo = std::isfinite(spec.min) ? spec.min : -1e6, hi = std::isfinite(spec.max) ? spec.max : 1e6;
      if (spec.minOpen) lo = std::nextafter(lo, hi) + 1e-6 * std::abs(hi - lo);
      if (spec.maxOpen) hi = std::nextafter(hi, lo) - 1e-6 * std::abs(hi - lo);
      const float speed = float(std::max(1e-3, 0.005 * std::max(std::abs(x), 0.1)));
      bool ch = ImGui::DragScalar(spec.key, ImGuiDataType_Double, &x, speed, &lo, &hi, "%.4g", ImGuiSliderFlags_AlwaysClamp);
      const std::string key = spec.key;
      live(spec.key, [&] { return doc.history().setParam(n.id, key, ParamValue{x}); },
           [&] {
             UiAction a;
             a.action = "set-param", a.node = n.id, a.text = key;
             a.value = json::Value::makeNumber(std::get<double>(blobtree::getParam(doc.tree().node(n.id), spec)));
             return a;
           },
           ch);
    } else if (spec.kind == ParamKind::Vector) {
      Vec3 p = std::get<Vec3>(v);
      double xs[3] = {p.x, p.y, p.z};
      bool ch = ImGui::DragScalarN(spec.key, ImGuiDataType_Double, xs, 3, 0.01f, nullptr, nullptr, "%.3g");
      const Vec3 q{xs[0], xs[1], xs[2]};
      const std::string key = spec.key;
      live(spec.key, [&] { return doc.history().setParam(n.id, key, ParamValue{q}); },
           [&] {
             UiAction a;
             a.action = "set-param", a.node = n.id, a.text = key;
             a.value = vecJson(std::get<Vec3>(blobtree::getParam(doc.tree().node(n.id), spec)));
             return a;
           },
           ch);
    } else if (spec.kind == ParamKind::Contours) {
      const auto& cs = std::get<blobtree::Contours>(v);
      std::size_t pts = 0;
      for (const auto& k : cs) pts += k.size();
      ImGui::Text("%s: %zu contour%s, %zu points", spec.key, cs.size(), cs.size() == 1 ? "" : "s", pts);
    } else if (spec.kind == ParamKind::Features) {
      const auto& fs = std::get<blobtree::ReliefFeatures>(v);
      ImGui::Text("%s: %zu", spec.key, fs.size());
    } else if (spec.kind == ParamKind::PointList) {
      ImGui::Text("%s: %zu points", spec.key, std::get<std::vector<Vec3>>(v).size());
    } else if (spec.kind == ParamKind::PointLists) {
      ImGui::Text("%s: %zu", spec.key, std::get<blobtree::PointLists>(v).size());
    } else if (spec.kind == ParamKind::NumberList) {
      const auto& xs = std::get<std::vector<double>>(v);
      if (xs.empty()) ImGui::TextDisabled("%s: none", spec.key);
      else ImGui::Text("%s: %zu, %.3g to %.3g", spec.key, xs.size(), *std::min_element(xs.begin(), xs.end()),
                       *std::max_element(xs.begin(), xs.end()));
    } else if (spec.kind == ParamKind::KernelName) {
      ImGui::Text("%s: %s", spec.key, std::string(blobtree::kernelName(std::get<blobtree::Kernel>(v))).c_str());
    } else if (spec.kind == ParamKind::CapsName) {
      ImGui::Text("%s: %s", spec.key, std::string(blobtree::capsName(std::get<blobtree::Caps>(v))).c_str());
    } else if (spec.kind == ParamKind::Range) {
      auto r = std::get<std::pair<double, double>>(v);
      ImGui::Text("%s: [%.3g, %.3g]", spec.key, r.first, r.second);
    }
    if (ImGui::IsItemHovered() && spec.doc && *spec.doc) ImGui::SetTooltip("%s", spec.doc);
    ImGui::PopID();
  }
}

}  // namespace blot::app::gui
