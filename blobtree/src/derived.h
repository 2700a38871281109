// Derived data per node revision, so that an edit rebuilds only what depends on it: what is built
// from a node's parameters — a planar primitive's template (curve fit and distance grid), a
// relief's factorisation and height field, the primitive's field object — and the node's
// bounds and Lipschitz bound, kept with the node (Node::derived) instead of in process-wide
// caches.
//
// A NodeDerived is made for one revision of a node (renewDerived, called by Tree::put) and
// never changes which revision it describes. Its built objects sit in slots shared between
// revisions whose inputs are equal (moving a part keeps its template; editing a relief's
// laplacian keeps its factorisation); each slot records the node it was made for and is used
// only for a node whose inputs equal that one's, so a node copied out of a tree and changed
// by hand never reads a stale object (it builds its own, uncached). Bounds and Lipschitz
// bounds depend on the subtree too: Tree replaces them when the node or a descendant changes.
// Thread-safety: every slot is built once under its own lock, by the first thread that asks.
#pragma once

#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <string>

#include <tbb/task_arena.h>

#include "blot/blobtree/error.h"
#include "blot/blobtree/node.h"
#include "blot/blobtree/poisson2d.h"
#include "blot/blobtree/template2d.h"

namespace blot::blobtree {
class ReliefSurface;
}

namespace blot::blobtree::detail {

class PlanarField;

// A value built on first use, once: the first caller builds it, concurrent callers wait for
// it, later callers read it without a lock. A blot::Error from the build is kept and thrown
// again to every caller (a bad node is not rebuilt on every use); other exceptions leave the
// value unbuilt. The caller's thread builds, with its lock held: builds must not ask for the
// same value again (none do: a node's objects depend only on its own inputs and children).
template <class T>
class Once {
 public:
  // The value; `built`, when given, is set to whether this call built it.
  template <class Make>
  const T& get(Make&& make, bool* built = nullptr) const {
    if (built) *built = false;
    if (!ready_.load(std::memory_order_acquire)) {
      std::lock_guard lock(mutex_);
      if (!ready_.load(std::memory_order_relaxed)) {
        if (built) *built = true;
        try {
          // Isolated: a build that runs parallel loops must not pick up, while it waits, an
          // outer task that asks for this same value (it would wait on its own lock).
          tbb::this_task_arena::isolate([&] { value_ = make(); });
        } catch (const Error&) {
          error_ = std::current_exception();
        }
        ready_.store(true, std::memory_order_release);
      }
    }
    if (error_) std::rethrow_exception(error_);
    return value_;
  }
  bool ready() const { return ready_.load(std::memory_order_acquire); }

 private:
  mutable std::mutex mutex_;
  mutable std::atomic<bool> ready_{false};
  mutable T value_{};
  mutable std::exception_ptr error_;
};

// The boundary of a relief: its template and the kept factorisation of the Laplacian on its
// inside nodes (relief.cpp).
struct ReliefDomain {
  std::shared_ptr<const Template2D> tpl;
  PoissonGrid grid;
  double template_ms = 0, factor_ms = 0;
};

// The revision of the node a slot was made for (without its own derived data).
using Source = std::shared_ptr<const Node>;

// Inputs: curve, grid, radius and whether the template is mirrored (a revolution whose curve
// crosses its axis).
struct ShapeSlot {
  Source source;
  Once<std::shared_ptr<const Template2D>> tpl;
  Once<std::shared_ptr<const ReliefDomain>> domain;  // reliefs only
};
// Inputs: the shape's, the kernel, laplacian and the four detail lists (reliefs only).
struct SurfaceSlot {
  Source source;
  Once<std::shared_ptr<const ReliefSurface>> surface;
};
// Inputs: every parameter of the planar node (the plane frame, width, length, caps, thickness).
struct FieldSlot {
  Source source;
  Once<std::shared_ptr<const PlanarField>> field;
};

struct NodeDerived {
  std::shared_ptr<const ShapeSlot> shape;      // planar primitives
  std::shared_ptr<const SurfaceSlot> surface;  // reliefs
  std::shared_ptr<const FieldSlot> field;      // planar primitives
  // Of this revision of the node's subtree (Tree).
  Once<Box3> localBounds, bounds;
  Once<double> lipschitz;
};

// Whether a and b agree on the inputs of each slot.
bool sameShape(const Node& a, const Node& b);
bool sameSurface(const Node& a, const Node& b);
bool sameField(const Node& a, const Node& b);

// The slots of n's derived data that were made for n's inputs (null when n has none, or they
// were made for other inputs).
const ShapeSlot* shapeSlot(const Node& n);
const SurfaceSlot* surfaceSlot(const Node& n);
const FieldSlot* fieldSlot(const Node& n);

// Gives n new derived data for its current parameters: the built objects of `previous` (an
// earlier revision of the node, may be null) and of n's own derived data whose inputs equal
// n's are kept; bounds and Lipschitz bounds are fresh.
void renewDerived(Node& n, const Node* previous);
// New derived data with the same built objects and fresh bounds and Lipschitz bounds.
std::shared_ptr<const NodeDerived> withFreshBounds(const NodeDerived* d);

// Builds a planar node's template, height field (reliefs) and field object into its derived
// data now, unless it holds them. Throws NodeError naming the node and the key ("curve", a
// relief detail list) when they cannot be built. Nothing for other kinds of node.
void buildDerived(const Node& n);

// Throws NodeError "<type> "<name>" (id N): what" with the key (node.cpp).
[[noreturn]] void failNode(const Node& n, const std::string& key, const std::string& what);

// How often each derived object was built in this process (for tests and the stats panel).
struct DerivedCounters {
  std::atomic<std::size_t> templates{0};       // curve fits and templates
  std::atomic<std::size_t> factorisations{0};  // relief Laplacian factorisations
  std::atomic<std::size_t> surfaces{0};        // relief height fields (Poisson solves)
  std::atomic<std::size_t> fields{0};          // planar field objects
  std::atomic<std::size_t> bounds{0};          // local bounds of a node
  std::atomic<std::size_t> lipschitz{0};       // Lipschitz bounds of a node (whole field)
};
DerivedCounters& derivedCounters();

}  // namespace blot::blobtree::detail
