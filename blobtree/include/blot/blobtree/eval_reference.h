// The reference field evaluator: a plain recursive walk of the tree, in double precision,
// one point at a time. It defines what the field is; the compiled program (program.h) must
// agree with it (tests/test_conformance.cpp). Use it for checks and for one-off queries;
// use Program for anything that evaluates many points.
#pragma once

#include <map>
#include <memory>

#include "blot/blobtree/node.h"

namespace blot::blobtree {

struct FieldSample {
  double value = 0;
  Vec3 gradient;  // df/dp; points inward (f increases inward); 0 outside the support
};

class ReferenceEvaluator {
 public:
  // Keeps a reference to the tree, which must outlive the evaluator and not change while it
  // is used (build a new evaluator after an edit). Thread-safe for concurrent queries.
  explicit ReferenceEvaluator(const Tree& tree);
  // The evaluator refers to the tree, which must outlive it: a temporary would dangle.
  explicit ReferenceEvaluator(const Tree&&) = delete;

  double value(const Vec3& p) const { return sample(p, false).value; }
  FieldSample sample(const Vec3& p) const { return sample(p, true); }
  // The surface colour at p: primitives' colours blended by their field contributions
  // (blend-like operators) or taken from the active child (CSG), overridden by any colour
  // set on an operator above.
  Color color(const Vec3& p) const;

  // Same for any node of the tree, in that node's parent space.
  FieldSample sampleNode(NodeId id, const Vec3& p) const { return eval(id, p, true); }

 private:
  struct Record;
  FieldSample sample(const Vec3& p, bool grad) const;
  FieldSample eval(NodeId id, const Vec3& p, bool grad) const;
  FieldSample evalRaw(const Record& r, const Vec3& q, bool grad) const;
  double colorEval(NodeId id, const Vec3& p, Color& c) const;

  const Tree& tree_;
  std::map<NodeId, std::unique_ptr<Record>> records_;

 public:
  ~ReferenceEvaluator();
  ReferenceEvaluator(const ReferenceEvaluator&) = delete;
  ReferenceEvaluator& operator=(const ReferenceEvaluator&) = delete;
};

}  // namespace blot::blobtree
