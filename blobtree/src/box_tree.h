// A bounding-volume hierarchy over a fixed list of axis-aligned boxes (an operator's
// children), for the two questions that an operator with many children asks of them: which
// boxes overlap a query box, and what the summed weights of those boxes are. Built once in
// O(n log n) by median splits along the longest axis of the centres; a query costs
// O(log n + k) for k hits. Besides its bounds, each tree node keeps the largest lower and the
// smallest upper corner of its boxes: when those still overlap the query, every box below
// does, and the sum query takes the node's total without descending (dense clusters stay
// cheap).
//
// Empty boxes (lo > hi on some axis) overlap nothing and are left out of the tree.
// Immutable after build(); queries are thread-safe.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace blot::blobtree::detail {

template <class T>
class BoxTree {
 public:
  struct Box {
    T lo[3], hi[3];
  };

  // Indexes boxes[0 .. n); weights (one per box, or empty) feed sumOverlapping().
  void build(const std::vector<Box>& boxes, const std::vector<double>& weights = {}) {
    items_.clear();
    nodes_.clear();
    for (std::uint32_t i = 0; i < boxes.size(); ++i)
      if (!isEmpty(boxes[i])) items_.push_back(i);
    if (items_.empty()) return;
    std::vector<T> centre(3 * boxes.size());
    for (std::uint32_t i : items_)
      for (int a = 0; a < 3; ++a) centre[3 * i + a] = boxes[i].lo[a] / 2 + boxes[i].hi[a] / 2;
    nodes_.reserve(2 * items_.size() / kLeaf + 2);
    split(boxes, centre, 0, std::uint32_t(items_.size()));
    // Boxes and weights in item order, so that a node's items are contiguous.
    sorted_.resize(items_.size());
    prefix_.assign(items_.size() + 1, 0.0);
    for (std::size_t k = 0; k < items_.size(); ++k) {
      sorted_[k] = boxes[items_[k]];
      prefix_[k + 1] = prefix_[k] + (weights.empty() ? 0.0 : weights[items_[k]]);
    }
  }

  bool empty() const { return items_.empty(); }

  // Calls f(i) for every box i that overlaps q (closed intervals, as Box3::overlaps), in no
  // particular order, until f returns false; false if it was stopped.
  template <class F>
  bool forEachOverlapping(const Box& q, F&& f) const {
    if (nodes_.empty()) return true;
    std::uint32_t stack[kMaxDepth];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
      const Node& n = nodes_[stack[--sp]];
      if (!overlaps(n.bounds, q)) continue;
      if (n.right == 0 || covers(n, q)) {
        // A leaf, or a node whose boxes all overlap q.
        for (std::uint32_t k = n.begin; k < n.end; ++k)
          if ((n.right != 0 || overlaps(sorted_[k], q)) && !f(items_[k])) return false;
        continue;
      }
      stack[sp++] = n.right;
      stack[sp++] = n.left;
    }
    return true;
  }

  // The sum of the weights of the boxes that overlap q.
  double sumOverlapping(const Box& q) const {
    if (nodes_.empty()) return 0;
    double sum = 0;
    std::uint32_t stack[kMaxDepth];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
      const Node& n = nodes_[stack[--sp]];
      if (!overlaps(n.bounds, q)) continue;
      if (covers(n, q)) {
        sum += prefix_[n.end] - prefix_[n.begin];
      } else if (n.right == 0) {
        for (std::uint32_t k = n.begin; k < n.end; ++k)
          if (overlaps(sorted_[k], q)) sum += prefix_[k + 1] - prefix_[k];
      } else {
        stack[sp++] = n.right;
        stack[sp++] = n.left;
      }
    }
    return sum;
  }

  static bool isEmpty(const Box& b) { return !(b.lo[0] <= b.hi[0] && b.lo[1] <= b.hi[1] && b.lo[2] <= b.hi[2]); }
  static bool overlaps(const Box& a, const Box& b) {
    return a.lo[0] <= b.hi[0] && a.hi[0] >= b.lo[0] && a.lo[1] <= b.hi[1] && a.hi[1] >= b.lo[1] &&
           a.lo[2] <= b.hi[2] && a.hi[2] >= b.lo[2];
  }

 private:
  static constexpr std::uint32_t kLeaf = 4;
  // Median splits halve the count, so depth <= log2(n) + 1; 2 slots per level on the stack.
  static constexpr int kMaxDepth = 2 * 34;

  struct Node {
    Box bounds;            // union of the boxes below
    Box inner;             // lo: the largest lower corner; hi: the smallest upper corner
    std::uint32_t begin, end;   // items_[begin .. end)
    std::uint32_t left = 0, right = 0;  // children (0: a leaf; the root is never a child)
  };

  // Every box below n overlaps q.
  static bool covers(const Node& n, const Box& q) {
    return n.inner.lo[0] <= q.hi[0] && n.inner.hi[0] >= q.lo[0] && n.inner.lo[1] <= q.hi[1] &&
           n.inner.hi[1] >= q.lo[1] && n.inner.lo[2] <= q.hi[2] && n.inner.hi[2] >= q.lo[2];
  }

  std::uint32_t split(const std::vector<Box>& boxes, const std::vector<T>& centre, std::uint32_t begin,
                      std::uint32_t end) {
    const std::uint32_t self = std::uint32_t(nodes_.size());
    nodes_.push_back({});
    Node n;
    n.begin = begin, n.end = end;
    T clo[3], chi[3];
    for (int a = 0; a < 3; ++a) {
      const Box& b0 = boxes[items_[begin]];
      n.bounds.lo[a] = n.inner.lo[a] = b0.lo[a];
      n.bounds.hi[a] = n.inner.hi[a] = b0.hi[a];
      clo[a] = chi[a] = centre[3 * items_[begin] + a];
    }
    for (std::uint32_t k = begin; k < end; ++k) {
      const Box& b = boxes[items_[k]];
      for (int a = 0; a < 3; ++a) {
        n.bounds.lo[a] = std::min(n.bounds.lo[a], b.lo[a]);
        n.bounds.hi[a] = std::max(n.bounds.hi[a], b.hi[a]);
        n.inner.lo[a] = std::max(n.inner.lo[a], b.lo[a]);
        n.inner.hi[a] = std::min(n.inner.hi[a], b.hi[a]);
        clo[a] = std::min(clo[a], centre[3 * items_[k] + a]);
        chi[a] = std::max(chi[a], centre[3 * items_[k] + a]);
      }
    }
    if (end - begin > kLeaf) {
      int axis = 0;
      for (int a = 1; a < 3; ++a)
        if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
      const std::uint32_t mid = begin + (end - begin) / 2;
      std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                       [&](std::uint32_t x, std::uint32_t y) { return centre[3 * x + axis] < centre[3 * y + axis]; });
      n.left = split(boxes, centre, begin, mid);
      n.right = split(boxes, centre, mid, end);
    }
    nodes_[self] = n;
    return self;
  }

  std::vector<std::uint32_t> items_;  // box indices, each node's contiguous
  std::vector<Box> sorted_;           // boxes in item order
  std::vector<double> prefix_;        // prefix sums of the weights in item order
  std::vector<Node> nodes_;           // nodes_[0] is the root
};

}  // namespace blot::blobtree::detail
