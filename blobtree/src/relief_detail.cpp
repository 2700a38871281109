#include "blot/blobtree/relief_detail.h"

#include <cmath>

#include "blot/blobtree/error.h"

namespace blot::blobtree {

const std::vector<std::string>& reliefDetailLists() {
  static const std::vector<std::string> k = {"soft_bumps", "hard_bumps", "feature_lines", "refine"};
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
                                                 : "refine";
  return std::string(kind) + " " + std::to_string(d.index + 1);
}

const ReliefFeatures& reliefDetails(const Node& n, std::string_view list) {
  if (list == "soft_bumps") return n.soft_bumps;
  if (list == "hard_bumps") return n.hard_bumps;
  if (list == "feature_lines") return n.feature_lines;
  if (list == "refine") return n.refine;
  throw Error("a relief's details are in soft_bumps, hard_bumps, feature_lines or refine, not \"" + std::string(list) + "\"");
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

}  // namespace blot::blobtree
