#include "mesh_worker.h"

#include <algorithm>
#include <chrono>

#include "blot/blobtree/error.h"
#include "blot/polygonize/mesher.h"

namespace blot::app::gui {

using blobtree::Box3;

MeshWorker::MeshWorker(int resolution) : resolution_(resolution), thread_([this] { loop(); }) {}

MeshWorker::~MeshWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::uint64_t MeshWorker::request(blobtree::Tree tree, const Box3& dirty, bool full) {
  std::uint64_t gen;
  {
    std::lock_guard lock(mutex_);
    gen = ++latest_;
    // Newest wins: a waiting request is replaced, but its dirty box is kept.
    Box3 d = dirty;
    bool f = full;
    if (pending_) d.extend(pending_->dirty), f = f || pending_->full;
    pending_ = Request{std::move(tree), d, f, gen};
  }
  wake_.notify_all();
  return gen;
}

std::optional<MeshResult> MeshWorker::take() {
  std::lock_guard lock(mutex_);
  std::optional<MeshResult> r = std::move(done_);
  done_.reset();
  return r;
}

void MeshWorker::wait(int ms) const {
  std::unique_lock lock(mutex_);
  finished_.wait_for(lock, std::chrono::milliseconds(ms), [&] { return done_.has_value() || (!pending_ && !running_); });
}

bool MeshWorker::idle() const {
  std::lock_guard lock(mutex_);
  return !pending_ && !running_ && !done_;
}

namespace {

// `newer` after what `into` holds (nothing when null).
void append(std::shared_ptr<MeshPieces>& into, std::shared_ptr<MeshPieces> newer) {
  if (!newer) return;
  if (into) into->merge(std::move(*newer));
  else into = std::move(newer);
}

Box3 boundsOf(const polygonize::Mesh& m) {
  Box3 b;
  for (const auto& p : m.positions) b.extend(m.origin + blobtree::Vec3{p.x, p.y, p.z});
  return b;
}

}  // namespace

void MeshWorker::publish(MeshResult&& r) {
  // In order: the pieces of a result replaced unread, of results superseded since, and this
  // result's own (a result without pieces failed: the next one re-meshes everything).
  if (r.pieces) {
    std::shared_ptr<MeshPieces> merged = done_ ? done_->pieces : nullptr;
    append(merged, std::move(unsent_));
    append(merged, std::move(r.pieces));
    r.pieces = std::move(merged);
  }
  unsent_.reset();
  done_ = std::move(r);
}

void MeshWorker::loop() {
  std::unique_ptr<polygonize::Mesher> mesher;
  // What earlier, cancelled runs left undone (their bricks may have been dropped).
  Box3 carried;
  bool carriedFull = false;
  bool meshedEmpty = false;  // the mesher's lattice was made for an empty tree
  for (;;) {
    Request req;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || pending_.has_value(); });
      if (stop_) return;
      req = std::move(*pending_);
      pending_.reset();
      running_ = true;
    }
    req.dirty.extend(carried);
    req.full = req.full || carriedFull;
    // Cancel when a newer request arrives (checked between chunks of bricks).
    polygonize::MeshOptions opt;
    opt.resolution = resolution_;
    opt.progress = [&](double) {
      std::lock_guard lock(mutex_);
      return !stop_ && latest_ == req.generation;
    };
    MeshResult res;
    res.generation = req.generation;
    const auto start = std::chrono::steady_clock::now();
    bool cancelled = false, fullRun = req.full;
    try {
      // 1. A fresh mesher when asked, or when the model's size left the lattice's range
      //    (its cell size is fixed from the bounds it was made for).
      //    A lattice made for an empty tree has an arbitrary cell size: it never fits.
      Box3 b = req.tree.worldBounds();
      double longest = b.isEmpty() ? 0 : std::max({b.size().x, b.size().y, b.size().z});
      bool fits = mesher && !meshedEmpty &&
                  (b.isEmpty() || (longest / mesher->cellSize() <= 1.5 * resolution_ &&
                                   longest / mesher->cellSize() >= 0.67 * resolution_));
      const polygonize::Mesh* m;
      if (req.full || !fits) {
        fullRun = true;
        // 1b. A coarse mesh first (half the resolution, about a quarter of the bricks): the
        //     new volume is shown sooner; the full mesh for the same request follows.
        if (resolution_ >= 64 && !b.isEmpty()) {
          polygonize::MeshOptions co = opt;
          co.resolution = resolution_ / 2;
          polygonize::Mesher coarse(req.tree, co);
          MeshResult pre;
          pre.generation = req.generation;
          pre.mesh = std::make_shared<const polygonize::Mesh>(coarse.remesh(req.tree));
          pre.pieces = std::make_shared<MeshPieces>(MeshPieces::changedIn(coarse));
          pre.bounds = boundsOf(*pre.mesh);
          pre.bricksMeshed = coarse.stats().bricksMeshed;
          pre.preview = true;
          pre.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
          {
            std::lock_guard lock(mutex_);
            if (latest_ == req.generation) publish(std::move(pre));
          }
          finished_.notify_all();
        }
        mesher = std::make_unique<polygonize::Mesher>(req.tree, opt);
        meshedEmpty = b.isEmpty();
        m = &mesher->remesh(req.tree);
      } else {
        // 2. Otherwise re-mesh only the bricks that meet the dirty box.
        m = &mesher->update(req.tree, req.dirty);
        res.incremental = true;
      }
      res.bricksMeshed = mesher->stats().bricksMeshed;
      res.mesh = std::make_shared<const polygonize::Mesh>(*m);
      res.pieces = std::make_shared<MeshPieces>(MeshPieces::changedIn(*mesher));
      res.bounds = boundsOf(*m);
      carried = Box3{}, carriedFull = false;
    } catch (const Error& e) {
      std::lock_guard lock(mutex_);
      cancelled = stop_ || latest_ != req.generation;
      if (cancelled) {
        // 3. Superseded: the next run re-meshes what this one touched.
        carried = req.dirty, carriedFull = fullRun;
      } else {
        res.error = e.what();
        mesher.reset();  // start clean next time
        carried = Box3{}, carriedFull = true;
      }
    } catch (const std::exception& e) {
      res.error = e.what();
      mesher.reset();
      carried = Box3{}, carriedFull = true;
    }
    res.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    {
      std::lock_guard lock(mutex_);
      running_ = false;
      // 4. Publish unless superseded; an older unread result is replaced. A superseded
      //    result's pieces are kept for the next one (the mesher has moved past them).
      if (!cancelled && latest_ == req.generation) {
        publish(std::move(res));
      } else {
        append(unsent_, std::move(res.pieces));
      }
    }
    finished_.notify_all();
  }
}

}  // namespace blot::app::gui
