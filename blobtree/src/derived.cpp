// Derived data per node revision: which inputs each built object depends on, how a new
// revision keeps the objects of an older one, and the explicit build used by the loader and
// the edit transactions (derived.h).
#include "derived.h"

#include "blot/blobtree/relief.h"
#include "sketch_primitive.h"

namespace blot::blobtree::detail {

bool sameShape(const Node& a, const Node& b) {
  return (a.type == NodeType::Revolution) == (b.type == NodeType::Revolution) && a.grid == b.grid &&
         a.radius == b.radius && a.curve == b.curve;
}

bool sameSurface(const Node& a, const Node& b) {
  return a.type == NodeType::Relief && b.type == NodeType::Relief && sameShape(a, b) && a.kernel == b.kernel &&
         a.laplacian == b.laplacian && a.soft_bumps == b.soft_bumps && a.hard_bumps == b.hard_bumps &&
         a.feature_lines == b.feature_lines && a.refine == b.refine && a.align == b.align;
}

bool sameField(const Node& a, const Node& b) {
  if (a.type == NodeType::Patch || b.type == NodeType::Patch)
    return a.type == b.type && a.kernel == b.kernel && a.radius == b.radius && a.thickness == b.thickness &&
           a.points == b.points && a.patch_rows == b.patch_rows && a.patch_cols == b.patch_cols &&
           a.span_u == b.span_u && a.span_v == b.span_v && a.curve == b.curve;
  if (a.type != b.type || a.kernel != b.kernel || a.center != b.center || a.plane_x != b.plane_x ||
      a.plane_y != b.plane_y || !sameShape(a, b))
    return false;
  switch (a.type) {
    case NodeType::Inflation: return a.width == b.width;
    case NodeType::Sweep: return a.length == b.length && a.caps == b.caps;
    case NodeType::Relief: return a.thickness == b.thickness && a.relief_solid == b.relief_solid && sameSurface(a, b);
    default: return true;
  }
}

namespace {

// The slot `member` of n's derived data when it was made for n's inputs (`same`).
template <class Slot>
const Slot* slotFor(const Node& n, std::shared_ptr<const Slot> NodeDerived::*member,
                    bool (*same)(const Node&, const Node&)) {
  const NodeDerived* d = n.derived.get();
  return d && d->*member && same(*(d->*member)->source, n) ? (d->*member).get() : nullptr;
}

}  // namespace

const ShapeSlot* shapeSlot(const Node& n) { return slotFor(n, &NodeDerived::shape, sameShape); }
const SurfaceSlot* surfaceSlot(const Node& n) { return slotFor(n, &NodeDerived::surface, sameSurface); }
const FieldSlot* fieldSlot(const Node& n) { return slotFor(n, &NodeDerived::field, sameField); }

void renewDerived(Node& n, const Node* previous) {
  auto d = std::make_shared<NodeDerived>();
  if (hasBuiltField(n.type)) {
    // The earlier revisions whose built objects may be kept: the record being replaced, and
    // the revision the node was copied from.
    const NodeDerived* olds[2] = {previous ? previous->derived.get() : nullptr, n.derived.get()};
    Source source;
    auto snapshot = [&] {
      if (!source) {
        Node s = n;
        s.derived = {};
        source = std::make_shared<const Node>(std::move(s));
      }
      return source;
    };
    // Each slot: an old one made for the same inputs, else a new empty one for this revision.
    auto keepOrMake = [&]<class Slot>(std::shared_ptr<const Slot> NodeDerived::*member,
                                      bool (*same)(const Node&, const Node&)) {
      for (const NodeDerived* o : olds)
        if (!(d.get()->*member) && o && o->*member && same(*(o->*member)->source, n)) d.get()->*member = o->*member;
      if (!(d.get()->*member)) {
        auto s = std::make_shared<Slot>();
        s->source = snapshot();
        d.get()->*member = std::move(s);
      }
    };
    if (isPlanarPrimitive(n.type)) keepOrMake(&NodeDerived::shape, sameShape);
    if (n.type == NodeType::Relief) keepOrMake(&NodeDerived::surface, sameSurface);
    keepOrMake(&NodeDerived::field, sameField);
  }
  n.derived.ptr = std::move(d);
}

std::shared_ptr<const NodeDerived> withFreshBounds(const NodeDerived* d) {
  auto out = std::make_shared<NodeDerived>();
  if (d) out->shape = d->shape, out->surface = d->surface, out->field = d->field;
  return out;
}

void buildDerived(const Node& n) {
  if (!hasBuiltField(n.type)) return;
  // A patch has no template: its field's errors are about the surface and its trim.
  if (n.type == NodeType::Patch) {
    try {
      planarField(n);
    } catch (const NodeError&) {
      throw;
    } catch (const Error& e) {
      failNode(n, "trim", e.what());
    }
    return;
  }
  // The template first: its errors are about the curve.
  try {
    sketchTemplate(n);
  } catch (const NodeError&) {
    throw;
  } catch (const Error& e) {
    failNode(n, "curve", std::string("curve: ") + e.what());
  }
  // A relief's height field: its errors name the detail list that cannot be used.
  if (n.type == NodeType::Relief) {
    try {
      ReliefSurface::of(n);
    } catch (const NodeError& e) {
      failNode(n, e.key(), e.message());
    } catch (const Error& e) {
      failNode(n, "", e.what());
    }
  }
  planarField(n);
}

DerivedCounters& derivedCounters() {
  static DerivedCounters c;
  return c;
}

}  // namespace blot::blobtree::detail
