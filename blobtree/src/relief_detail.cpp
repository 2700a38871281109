#include "blot/blobtree/relief_detail.h"

#include <algorithm>
#include <cmath>

#include "blot/blobtree/error.h"

namespace blot::blobtree {

const std::vector<std::string>& reliefDetailLists() {
  static const std::vector<std::string> k = {"soft_bumps", "hard_bumps", "feature_lines", "refine", "align"};
  return k;
}

bool isReliefDetailList(std::string_view list) {
  for (const std::string& l : reliefDetailLists())
    if (l == list) return true;
  return false;
}

std::string_view detailValueKey(std::string_view list) {
  if (list == "soft_bumps") return "f";
  if (list == "hard_bumps") return "q";
  if (list == "feature_lines") return "p";
  return {};
}

std::string_view detailWidthKey(std::string_view list) {
  if (list == "hard_bumps") return "band";
  if (list == "feature_lines") return "gamma";
  return {};
}

std::string detailLabel(const ReliefDetailRef& d) {
  const char* kind = d.list == "soft_bumps"      ? "soft bump"
                     : d.list == "hard_bumps"    ? "hard bump"
                     : d.list == "feature_lines" ? "crease"
                     : d.list == "refine"        ? "refine"
                                                 : "align";
  return std::string(kind) + " " + std::to_string(d.index + 1);
}

const ReliefFeatures& reliefDetails(const Node& n, std::string_view list) {
  if (list == "soft_bumps") return n.soft_bumps;
  if (list == "hard_bumps") return n.hard_bumps;
  if (list == "feature_lines") return n.feature_lines;
  if (list == "refine") return n.refine;
  if (list == "align") return n.align;
  throw Error("a relief's details are in soft_bumps, hard_bumps, feature_lines, refine or align, not \"" + std::string(list) + "\"");
}

namespace {

// The relief and its list, checked.
const ReliefFeatures& checkedList(const Tree& tree, const ReliefDetailRef& d) {
  if (!tree.contains(d.relief) || tree.node(d.relief).type != NodeType::Relief)
    throw Error("#" + std::to_string(d.relief) + " is not a relief of the model");
  const ReliefFeatures& l = reliefDetails(tree.node(d.relief), d.list);
  if (d.index >= l.size())
    throw Error("relief #" + std::to_string(d.relief) + " has " + std::to_string(l.size()) + " " + d.list + ", so no " +
                d.list + "[" + std::to_string(d.index) + "]");
  return l;
}

}  // namespace

const ReliefFeature& reliefDetail(const Tree& tree, const ReliefDetailRef& d) { return checkedList(tree, d)[d.index]; }

EditResult setReliefDetail(EditHistory& history, const ReliefDetailRef& d, std::string_view key, double value) {
  ReliefFeatures l = checkedList(history.tree(), d);
  const std::string_view vk = detailValueKey(d.list), wk = detailWidthKey(d.list);
  const std::string where = detailLabel(d) + " of relief #" + std::to_string(d.relief);
  if (!vk.empty() && key == vk) {
    if (!(std::abs(value) <= 100)) throw Error(std::string(key) + " of the " + where + " must be in [-100, 100]");
    l[d.index].value = value;
  } else if (!wk.empty() && key == wk) {
    if (!(value > 0 && value <= 1)) throw Error(std::string(key) + " of the " + where + " must be in (0, 1]");
    l[d.index].width = value;
  } else {
    std::string keys = std::string(vk) + (wk.empty() ? "" : " or " + std::string(wk));
    throw Error("the " + where + (keys.empty() ? " has no value to set" : " takes " + keys) + ", not \"" +
                std::string(key) + "\"");
  }
  return history.setParam(d.relief, d.list, l);
}

EditResult removeReliefDetail(EditHistory& history, const ReliefDetailRef& d) {
  ReliefFeatures l = checkedList(history.tree(), d);
  l.erase(l.begin() + std::ptrdiff_t(d.index));
  return history.setParam(d.relief, d.list, l);
}

double reliefSize(const Node& n) {
  Box2 b;
  for (const auto& c : n.curve)
    for (const auto& q : c) b.extend(q);
  return 0.5 * std::max(b.hi.x - b.lo.x, b.hi.y - b.lo.y);
}

void keepReliefDetailsInWorldUnits(Node& n, double oldSize) {
  const double S = reliefSize(n);
  if (!(oldSize > 0) || !(S > 0) || S == oldSize) return;
  const double k = S / oldSize;
  auto laplacian = [&](double v) { return std::clamp(v * k, -100.0, 100.0); };
  auto length = [&](double v) { return std::clamp(v / k, 1e-6, 1.0); };
  n.laplacian = laplacian(n.laplacian);
  n.thickness = length(n.thickness);
  for (auto& b : n.soft_bumps) b.value = laplacian(b.value);
  for (auto& b : n.hard_bumps) b.value = laplacian(b.value), b.width = length(b.width);
  for (auto& l : n.feature_lines) l.width = length(l.width);
}

EditResult setReliefCurve(EditHistory& history, NodeId id, const Contours& curve) {
  const Node old = history.tree().node(id);  // a copy; throws for an unknown id
  if (old.type != NodeType::Relief) throw Error("#" + std::to_string(id) + " is not a relief");
  Node next = old;
  next.curve = curve;
  keepReliefDetailsInWorldUnits(next, reliefSize(old));
  history.beginGroup("relief curve");
  try {
    history.setParam(id, "curve", curve);
    for (const char* key : {"laplacian", "thickness", "soft_bumps", "hard_bumps", "feature_lines"}) {
      const ParamSpec& spec = *findParam(NodeType::Relief, key);
      const ParamValue v = getParam(next, spec);
      if (!(v == getParam(old, spec))) history.setParam(id, key, v);
    }
    EditResult r = history.endGroup();
    r.id = id;
    return r;
  } catch (const Error&) {
    try {
      history.cancelGroup();  // (a failed edit may have abandoned the group already)
    } catch (const Error&) {
    }
    throw;
  }
}

}  // namespace blot::blobtree
