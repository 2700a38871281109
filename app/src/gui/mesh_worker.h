// The mesh worker: polygonizes the BlobTree off the UI thread (DESIGN.md "Edits, caches and
// interactivity": the UI never blocks on meshing).
//
// The UI thread posts a snapshot of the tree with the world box its last edit changed; the
// worker keeps one polygonize::Mesher, so an edit re-meshes only the bricks that meet the
// dirty box (Mesher::update), and starts afresh when the model outgrows or shrinks far below
// the mesher's lattice; such a full run first publishes a coarse mesh at half the resolution
// so that a new volume is shaded sooner, then the full one. The newest request wins: a request that arrives while the worker is
// meshing cancels that work through the mesher's progress hook, and the dirty boxes of
// cancelled work are carried into the next run so nothing is missed. Finished meshes are
// picked up by the UI thread with take() and swapped in there, with the bricks that changed
// since the previous one taken (MeshPieces), so that the UI uploads only those.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "blot/blobtree/node.h"
#include "blot/polygonize/mesh.h"
#include "brick_buffers.h"

namespace blot::app::gui {

struct MeshResult {
  std::shared_ptr<const polygonize::Mesh> mesh;
  // What changed since the previous result taken, brick by brick (for MeshView::apply);
  // results replaced before they were taken are merged in.
  std::shared_ptr<MeshPieces> pieces;
  blobtree::Box3 bounds;  // of the mesh's vertices (world)
  std::uint64_t generation = 0;  // the request it answers
  double milliseconds = 0;       // meshing time
  std::size_t bricksMeshed = 0;  // bricks (re)meshed by this run
  bool incremental = false;      // an update of dirty bricks (else a full mesh)
  bool preview = false;          // a coarse first mesh; the full one for the same request follows
  std::string error;             // non-empty when meshing failed (the mesh is then null)
};

class MeshWorker {
 public:
  // `resolution`: cells along the longest side of the model's bounds.
  explicit MeshWorker(int resolution = 128);
  ~MeshWorker();  // cancels any work and joins the thread
  MeshWorker(const MeshWorker&) = delete;
  MeshWorker& operator=(const MeshWorker&) = delete;

  // Queues meshing of `tree` (a copy the worker owns). `dirty` is the world box changed
  // since the previous request; `full` re-meshes everything (a newly opened scene).
  // Returns the request's generation. Call from the UI thread.
  std::uint64_t request(blobtree::Tree tree, const blobtree::Box3& dirty, bool full);

  // The newest finished result not taken yet (older finished ones are dropped).
  std::optional<MeshResult> take();

  // No request waiting or running and no result waiting to be taken.
  bool idle() const;
  // Waits until a result is ready or the worker is idle, at most `ms` milliseconds.
  void wait(int ms) const;

 private:
  void loop();
  // Makes `r` the result to take (call with mutex_ held); pieces not taken yet are merged.
  void publish(MeshResult&& r);

  struct Request {
    blobtree::Tree tree;
    blobtree::Box3 dirty;
    bool full = false;
    std::uint64_t generation = 0;
  };

  const int resolution_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  mutable std::condition_variable finished_;
  std::optional<Request> pending_;
  std::optional<MeshResult> done_;
  std::shared_ptr<MeshPieces> unsent_;  // pieces of results superseded before publishing
  bool running_ = false, stop_ = false;
  std::uint64_t latest_ = 0;  // the newest generation requested
  std::thread thread_;        // last: starts after the members above exist
};

}  // namespace blot::app::gui
