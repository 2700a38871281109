#include "modeler.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <csignal>
#include <filesystem>

#include "blot/blobtree/error.h"
#include "blot/blobtree/program.h"
#include "blot/python/script.h"
#include "blot/render/image.h"
#include "blot/sketch/paste.h"
#include "blot/sketch/stroke.h"
#include "blot/view/view.h"

namespace blot::app::gui {

using sketch::Action;
using sketch::StrokeSample;


Modeler::Modeler(const ModelerOptions& options, std::optional<Session> session)
    : opt_(options),
      window_(session ? session->view.width : options.width, session ? session->view.height : options.height,
              "Blot", queue_, !options.batch()),
      worker_(options.resolution),
      recovery_(options.recoveryFile, options.autosaveSeconds),
      session_(std::move(session)) {
  // 1. The document: the scene file given, with its camera as the start view (a script
  //    runs once the window is up, below).
  const bool startScript = !opt_.scene.empty() && python::isScript(opt_.scene);
  if (!opt_.scene.empty() && !startScript) doc_.open(opt_.scene);
  camera_.set(doc_.scene().camera);
  // 2. A replayed session starts from its own view (the strokes were drawn in it).
  if (session_) {
    camera_.set(session_->view.camera);
    replayDone_ = session_->events.empty();
    if (window_.width() != session_->view.width || window_.height() != session_->view.height)
      std::fprintf(stderr, "blot: warning: the window is %dx%d, not the session's %dx%d; pointer events may miss\n",
                   window_.width(), window_.height(), session_->view.width, session_->view.height);
  }
  for (const std::string& w : session_ ? session_->warnings : std::vector<std::string>{})
    std::fprintf(stderr, "blot: warning: %s\n", w.c_str());
  // The recording is on disk from the start (an empty session), then streams.
  if (!opt_.record.empty()) {
    recorder_.emplace(opt_.record, view::View{window_.width(), window_.height(), camera_.camera()});
    recorder_->flush();
  }
  nav_.layout(window_.width(), menuBarHeight_, window_.height() - statusHeight_);
  startRecovery();
  setStatus(doc_.tree().empty() && opt_.scene.empty()
                ? "Draw a closed contour on the canvas; cross a target in the menu to choose what it becomes."
                : openedMessage());
  if (startScript) this->startScript(opt_.scene, FileLoc{}, true);
}

Modeler::~Modeler() {
  if (exactTexture_) glDeleteTextures(1, &exactTexture_);
}

std::string Modeler::openedMessage() const {
  if (doc_.script().empty()) return "Opened " + doc_.path() + ".";
  return "Opened the Python script " + doc_.script() + ": it is not a scene file, so Save asks for a .json path to write the scene to.";
}

void Modeler::startRecovery() {
  // Batch runs that exit by themselves do not autosave; --stay sessions and people do. This
  // process's file is its own, so earlier sessions' files never stop autosave (an explicit
  // --recovery-file that holds one waits for the decision, see Recovery::blocked).
  recovery_.setEnabled(!opt_.batch() || opt_.stay);
  const auto& orphans = recovery_.orphans();
  if (orphans.empty()) {
    if (opt_.recover)
      std::fprintf(stderr, "blot: --recover: there is no recovery file of an earlier session %s %s\n",
                   recovery_.explicitPath() ? "at" : "in", recovery_.explicitPath() ? recovery_.path().c_str() : Recovery::stateDir().c_str());
    return;
  }
  if (opt_.recover) return recoverNewest();
  if (opt_.batch()) {
    // No prompt: say where the work is and leave it for a later start.
    std::string list;
    for (const Recovery::Orphan& o : orphans) list += "\n  " + o.path + " (autosaved " + o.when + ")";
    std::fprintf(stderr, "blot: %zu earlier session%s did not exit cleanly; the work is in:%s\n  (start with --recover to restore the newest)\n",
                 orphans.size(), orphans.size() == 1 ? "" : "s", list.c_str());
    // A --stay session autosaves: an explicit path's earlier work moves aside for it.
    while (!recovery_.orphans().empty() && (!recovery_.explicitPath() || opt_.stay)) {
      const std::string was = recovery_.orphans().front().path, kept = recovery_.keepForLater(0);
      if (kept.empty()) {
        report("cannot move " + was + " aside: autosave is off so that it is not overwritten");
        break;
      }
      if (kept != was) std::fprintf(stderr, "blot: the earlier work in %s is kept as %s (open it with: blot %s)\n", was.c_str(), kept.c_str(), kept.c_str());
    }
    return;
  }
  recoveryPrompt_ = true;
}

bool Modeler::recoverOrphan(std::size_t i) {
  const Recovery::Orphan o = recovery_.orphans().at(i);
  try {
    blobtree::Scene s = recovery_.load(i);
    camera_.set(s.camera);
    doc_.reset(std::move(s), "");
    doc_.changed(Box3{});  // recovered work is unsaved work
  } catch (const Error& e) {
    // An unreadable file goes aside under a name of its own; autosave goes on.
    const std::string aside = recovery_.keepCorrupt(i);
    const std::string msg = std::string("cannot recover: ") + e.what() +
                            (aside.empty() ? "; it could not be moved aside either" : "; the file is kept as " + aside);
    report(msg);
    if (!opt_.batch()) std::fprintf(stderr, "blot: %s\n", msg.c_str());
    return false;
  }
  // The work goes into this process's recovery file at once; then the orphan goes.
  const bool own = o.lockFd < 0;
  if (own) recovery_.restored(i);
  recovery_.setEnabled(true);
  bool wrote = false;
  const std::string err = recovery_.tick(doc_.scene(), doc_.revision(), true, window_.time(), true, &wrote);
  if (!own) {
    if (wrote) recovery_.restored(i);
    else recovery_.keepForLater(i);
  }
  if (!err.empty()) report(err + (own ? "" : " (the recovered file " + o.path + " is kept)"));
  setStatus("Recovered the unsaved work of an earlier session from " + o.path + " (autosaved " + o.when + ").");
  std::printf("blot: recovered %zu nodes from %s\n", doc_.tree().size(), o.path.c_str());
  std::fflush(stdout);
  return true;
}

void Modeler::recoverNewest() {
  // --recover: the newest orphan that can be read; the others stay for a later start.
  const std::size_t n = recovery_.orphans().size();
  while (!recovery_.orphans().empty()) {
    const Recovery::Orphan newest = recovery_.orphans().front();
    if (!recoverOrphan(0)) {
      if (!recovery_.orphans().empty() && recovery_.orphans().front().path == newest.path) return;  // not moved aside
      continue;
    }
    if (n > 1) {
      std::string rest;
      while (!recovery_.orphans().empty()) {
        const std::string kept = recovery_.keepForLater(0);
        if (kept.empty()) break;
        rest += "\n  " + kept;
      }
      std::fprintf(stderr, "blot: --recover: restored the newest of %zu recovery files, %s (autosaved %s); %s%s\n", n,
                   newest.path.c_str(), newest.when.c_str(), rest.empty() ? "" : "these are offered at the next start:", rest.c_str());
    }
    return;
  }
}

namespace {

volatile std::sig_atomic_t gSignal = 0;
extern "C" void onSignal(int sig) { gSignal = sig; }

}  // namespace

int Modeler::run() {
  // SIGINT and SIGTERM end the loop and take the clean exit below (the recording written,
  // unsaved work kept); a second one kills at once (SA_RESETHAND).
  struct sigaction sa {}, oldInt {}, oldTerm {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  gSignal = 0;
  sigaction(SIGINT, &sa, &oldInt);
  sigaction(SIGTERM, &sa, &oldTerm);
  while (!done_ && !gSignal) {
    // Frames are drawn when something happens; while only the mesh worker is busy the loop
    // waits for it (a frame drawn meanwhile would take the worker's CPU). While a script
    // runs, frames come with events, every 50 ms (its modal counts seconds) and when it
    // ends (the job wakes the loop), not as fast as they can: the script has the CPU.
    const bool input = !queue_.empty() || owner_ != Owner::None;
    const bool meshing = !worker_.idle();
    const bool scripting = scriptJob_ && !scriptJob_->finished();
    if (!input && meshing) worker_.wait(opt_.batch() ? 50 : 16);
    const bool busy = input || (!scripting && ((!replayDone_ && !meshing) || (opt_.batch() && !meshing)));
    window_.poll(!busy && !meshing);
    if (window_.shouldClose() || gSignal) break;
    frame();
  }
  const int sig = gSignal;
  if (sig) std::fprintf(stderr, "blot: %s: writing what is to be kept, then exiting\n", sig == SIGINT ? "interrupted (SIGINT)" : "terminated (SIGTERM)");
  // A script still running is stopped (its scene is not wanted any more); one inside a long
  // call into C ends that call first, so say what the exit waits for.
  if (scriptJob_) {
    scriptJob_->cancel();
    if (!scriptJob_->wait(1000))
      std::fprintf(stderr, "blot: waiting for the script %s to stop (a call into C it is in ends first)\n",
                   scriptJob_->path().c_str());
    scriptJob_.reset();
  }
  // A clean exit: the recording is written; the recovery file goes unless work is unsaved.
  if (recorder_) {
    try {
      recorder_->flush();
      std::printf("blot: recorded the session to %s\n", recorder_->path().c_str());
    } catch (const Error& e) {
      std::fprintf(stderr, "blot: %s\n", e.what()), ++failures_;
    }
  }
  if (recovery_.enabled() && !recovery_.blocked()) {
    if (doc_.modified()) {
      if (std::string err = recovery_.tick(doc_.scene(), doc_.revision(), true, 1e300, true); !err.empty())
        std::fprintf(stderr, "blot: %s\n", err.c_str()), ++failures_;
      else if (!opt_.batch() || sig)
        std::fprintf(stderr, "blot: unsaved work is kept in %s; it is offered at the next start\n", recovery_.path().c_str());
    } else {
      recovery_.remove();
    }
  }
  sigaction(SIGINT, &oldInt, nullptr);
  sigaction(SIGTERM, &oldTerm, nullptr);
  if (sig) return 128 + sig;
  return failures_ ? 1 : 0;
}

void Modeler::frame() {
  // 1. Input: the replay feeds events when the queue is drained (or cancels the script that
  //    runs); a finished script's scene and mesh results come in.
  ++frames_;
  replayStep();
  takeScript();
  takeMesh();
  FrameInput in = queue_.nextFrame();
  // While a script runs the pointer is ImGui's, where the script's modal takes it.
  const bool imguiHovered = ImGui::GetIO().WantCaptureMouse || scriptJob_;
  // The press decides the owner before ImGui sees it: ImGui gets the button only for its own.
  double imguiWheel = 0;
  for (const PointerEvent& e : in.events)
    if (e.kind == PointerEvent::Kind::Press && imguiHovered && owner_ != Owner::Blocked) owner_ = Owner::ImGui;
  window_.beginFrame(in, owner_ == Owner::ImGui, 0);
  nav_.layout(window_.width(), menuBarHeight_, window_.height() - statusHeight_);
  for (const PointerEvent& e : in.events) handle(e, imguiHovered, imguiWheel);
  ImGui::GetIO().MouseWheel = float(imguiWheel);
  if (in.pointerKnown) pointer_ = {in.x, in.y};
  keyboard();
  // 2. Panels, widgets and the model.
  drawUi();
  if (!drawInkCanvas() && !drawExactCanvas())
    meshView_.draw(camera_, meshBounds_, window_.fbWidth(), window_.fbHeight(),
                   double(window_.width()) / std::max(1, window_.height()));
  window_.endFrame();
  // 3. Edits go to the mesh worker; autosave; the title.
  requestMesh();
  updateInk();
  updateExact();
  bool autosaved = false;
  if (std::string err = recovery_.tick(doc_.scene(), doc_.revision(), doc_.modified(), window_.time(), false, &autosaved); !err.empty())
    report(err);
  // Batch runs say when they wrote (the tests wait for these lines instead of sleeping).
  if (autosaved && opt_.batch())
    std::printf("blot: autosaved %zu nodes to %s\n", doc_.tree().size(), recovery_.path().c_str()), std::fflush(stdout);
  // The recording streams: the file is complete up to its last write, a few seconds ago.
  if (recorder_) {
    try {
      if (recorder_->stream(window_.time()) && opt_.batch())
        std::printf("blot: recording: %zu events in %s\n", recorder_->size(), recorder_->path().c_str()), std::fflush(stdout);
    } catch (const Error& e) {
      report(std::string("the recording cannot be written: ") + e.what());
    }
  }
  std::string title = "Blot - " +
                      (!doc_.path().empty() ? doc_.path() : doc_.script().empty() ? std::string("untitled") : "untitled, from " + doc_.script()) +
                      (doc_.modified() ? " *" : "");
  if (title != lastTitle_) window_.setTitle(title), lastTitle_ = title;
  // 4. Batch mode: when everything has settled, the final frame is the screenshot.
  if (batchDone()) {
    if (++finishFrames_ >= 3) {
      finish();
      if (!opt_.stay) done_ = true;
    }
  } else {
    finishFrames_ = 0;
  }
  window_.swap();
}

bool Modeler::batchDone() const {
  return opt_.batch() && finishFrames_ >= 0 && replayDone_ && !scriptJob_ && queue_.empty() && owner_ == Owner::None &&
         worker_.idle() && shownGeneration_ == requestedGeneration_ &&
         (!inkMode_ || (!ink_.busy() && ink_.strokesFor(inkKey()))) && (!exactMode_ || exact_.settledFor(inkKey()));
}

void Modeler::finish() {
  finishFrames_ = -1000000;  // once
  if (recorder_) std::printf("blot: the replay is done; %zu events recorded\n", recorder_->size()), std::fflush(stdout);
  if (!opt_.screenshot.empty()) screenshot(opt_.screenshot);
  if (!opt_.save.empty()) {
    try {
      doc_.save(opt_.save, camera_.camera());
      std::printf("blot: saved %s (%zu nodes)\n", opt_.save.c_str(), doc_.tree().size());
    } catch (const Error& e) {
      report(e.what());
    }
  }
}

void Modeler::screenshot(const std::string& path) {
  // The back buffer of this frame, bottom row first in GL: flipped into a top-first image.
  const int w = window_.fbWidth(), h = window_.fbHeight();
  std::vector<unsigned char> px(std::size_t(w) * std::size_t(h) * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, px.data());
  render::Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = &px[(std::size_t(h - 1 - y) * std::size_t(w) + std::size_t(x)) * 3];
      img.set(x, y, {render::decodeSrgb(p[0]), render::decodeSrgb(p[1]), render::decodeSrgb(p[2])});
    }
  try {
    render::writePng(img, path);
    std::printf("blot: wrote the screenshot %s (%dx%d)\n", path.c_str(), w, h);
  } catch (const Error& e) {
    report(e.what());
  }
}

void Modeler::setStatus(const std::string& msg, bool error) { status_ = msg, statusError_ = error; }

void Modeler::report(const std::string& msg) {
  setStatus(msg, true);
  if (opt_.batch()) {
    std::fprintf(stderr, "blot: %s\n", msg.c_str());
    ++failures_;
  }
}

Rect Modeler::canvasArea() const {
  return {panelWidth_, menuBarHeight_, nav_.left(), window_.height() - statusHeight_};
}

// ---- Pointer gestures ---------------------------------------------------------------------

void Modeler::handle(const PointerEvent& e, bool imguiHovered, double& imguiWheel) {
  using K = PointerEvent::Kind;
  const P2 p{e.x, e.y};
  auto record = [&] {
    if (recorder_) recorder_->pointer(e);
  };
  switch (e.kind) {
    case K::Wheel:
      // The wheel scrolls a panel under the pointer, else zooms (an accelerator).
      if (imguiHovered) {
        imguiWheel += e.wheel;
        return;
      }
      record();
      camera_.zoom(std::pow(1.15, e.wheel));
      return;
    case K::Press: {
      if (owner_ == Owner::ImGui || owner_ == Owner::Blocked) return;  // decided in frame()
      record();
      gesture_ = {{e.x, e.y, e.t_ms}};
      if (NavPart part = nav_.hit(p); part != NavPart::None) {
        owner_ = Owner::Nav;
        nav_.press(part, p);
      } else if (menu_.isOpen()) {
        owner_ = Owner::Menu;
        menuFired_ = false;
      } else if (HandlePart hp = canvasArea().contains(p) ? handleHit(p) : HandlePart::None; hp != HandlePart::None) {
        owner_ = Owner::Handle;
        beginDrag(p, hp);
      } else {
        owner_ = Owner::Canvas;
      }
      return;
    }
    case K::Move: {
      if (owner_ == Owner::None || owner_ == Owner::ImGui || owner_ == Owner::Blocked) return;  // hovering
      record();
      const P2 last = gesture_.empty() ? p : P2{gesture_.back().x, gesture_.back().y};
      gesture_.push_back({e.x, e.y, e.t_ms});
      if (owner_ == Owner::Nav) {
        NavWidgets::Drag d = nav_.move(p);
        if (d.part == NavPart::Orbit) camera_.orbit(d.dx * 0.01, d.dy * 0.01);
        if (d.part == NavPart::Zoom) camera_.zoom(std::exp(d.dx * 0.01));
        if (d.part == NavPart::Pan) camera_.pan(2 * d.dx, 2 * d.dy, window_.height());
      } else if (owner_ == Owner::Handle) {
        moveDrag(p);
      } else if (owner_ == Owner::Menu && !menuFired_) {
        // CrossY: the command fires as the stroke crosses its target line.
        if (const MenuTarget* t = menu_.crossed(last, p)) {
          menuFired_ = true;
          choose(*t);
        }
      }
      return;
    }
    case K::Release: {
      const Owner o = owner_;
      owner_ = Owner::None;
      if (o == Owner::ImGui || o == Owner::None || o == Owner::Blocked) return;
      record();
      gesture_.push_back({e.x, e.y, e.t_ms});
      if (o == Owner::Nav) {
        performNav(nav_.release(p));
      } else if (o == Owner::Handle) {
        moveDrag(p);
        endDrag(gesture_);
      } else if (o == Owner::Menu && !menuFired_) {
        if (sketch::isTap(gesture_)) {
          // A tap on a target chooses it; a tap elsewhere puts the stroke away.
          if (const MenuTarget* t = menu_.at(p)) {
            choose(*t);
          } else {
            menu_.close(), pending_.clear(), pendingOptions_.reset();
            setStatus("Stroke put away.");
          }
        } else {
          // A drag that crossed no target is the next stroke.
          menu_.close(), pending_.clear(), pendingOptions_.reset();
          finishStroke(gesture_);
        }
      } else if (o == Owner::Canvas) {
        finishStroke(gesture_);
      }
      gesture_.clear();
      return;
    }
  }
}

bool Modeler::overModel(const std::vector<StrokeSample>& samples) const {
  // Rays through the centre of the stroke's box and 16 of its samples against the field (the
  // sketcher's placement rays, fewer of them).
  if (doc_.tree().empty()) return false;
  const view::ViewRays rays(view());
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& s : samples) x0 = std::min(x0, s.x), y0 = std::min(y0, s.y), x1 = std::max(x1, s.x), y1 = std::max(y1, s.y);
  std::vector<view::Ray> r{rays.ray(0.5 * (x0 + x1), 0.5 * (y0 + y1))};
  const std::size_t step = std::max<std::size_t>(1, samples.size() / 16);
  for (std::size_t i = 0; i < samples.size(); i += step) r.push_back(rays.ray(samples[i].x, samples[i].y));
  const std::vector<view::TraceHit> hits = surface().cast(r);
  return std::any_of(hits.begin(), hits.end(), [](const view::TraceHit& h) { return h.hit; });
}

namespace {

// The window box of a stroke's samples (where the crossing menu opens beside it).
Rect strokeBox(const std::vector<StrokeSample>& samples) {
  Rect box{1e300, 1e300, -1e300, -1e300};
  for (const auto& s : samples)
    box.x0 = std::min(box.x0, s.x), box.y0 = std::min(box.y0, s.y), box.x1 = std::max(box.x1, s.x), box.y1 = std::max(box.y1, s.y);
  return box;
}

}  // namespace

void Modeler::finishStroke(const std::vector<StrokeSample>& samples) {
  // A tap selects what is under it; a scribble erases the part it is drawn over (§5). A
  // stroke replayed from a stroke file (its options set first) is a sketch stroke whatever
  // its shape: a four-winged outline can wind like a scribble.
  if (!pendingOptions_ && sketch::isTap(samples)) {
    if (!samples.empty()) tapSelect({samples.back().x, samples.back().y});
    return;
  }
  if (!pendingOptions_ && sketch::isScribble(samples)) {
    scribbleDelete(samples);
    return;
  }
  // 1. Filter as the sketcher will: a shape needs a closed contour that does not cross itself.
  try {
    sketch::FilteredStroke f = sketch::filterStroke(samples, {}, strokeIndex_);
    // An open stroke from and to the selected part's contour oversketches it
    // (oversketch.cpp); else, drawn on the model, it is a tube on its surface (surface_tube.cpp).
    if (!f.closed && !pendingOptions_ && oversketch(samples)) return;
    // A replayed stroke whose action needs no menu choice (an axis, an erase, a surface stroke
    // with its brush, an oversketch: which part it edits is the sketcher's to find) goes to
    // the sketcher as drawn.
    if (pendingOptions_) {
      const Action a = pendingOptions_->action;
      if (a == Action::Axis || a == Action::Erase || a == Action::Surface || a == Action::Oversketch) {
        pending_ = samples;
        fire(a);
        return;
      }
    }
    // A straight open stroke after a revolve: the menu offers to redraw its axis there.
    if (!f.closed && !pendingOptions_ && doc_.lastPrimitive() != blobtree::kNoNode &&
        doc_.tree().node(doc_.lastPrimitive()).type == blobtree::NodeType::Revolution && f.length > 0 &&
        std::hypot(samples.back().x - samples.front().x, samples.back().y - samples.front().y) >= 0.9 * f.length) {
      pending_ = samples;
      menu_.open({Action::Axis}, strokeBox(samples), canvasArea(), overModel(samples));
      setStatus("Cross Axis to turn the last revolution's profile about this line (beside it: a ring; across it: a solid), "
                "or Tube.");
      return;
    }
    // A relief boundary drawn in open strokes: a replayed piece, or a stroke from an end of
    // the pieces so far, goes on with it.
    const bool replayedPiece = pendingOptions_ && pendingOptions_->action == Action::ReliefBoundary;
    if (!f.closed && (replayedPiece || (!pendingOptions_ && doc_.continuesOpenBoundary(samples, camera_.camera())))) {
      pending_ = samples;
      fire(Action::ReliefBoundary);
      return;
    }
    // With a relief to detail, an open stroke may be a crease or a refine curve as well as a
    // tube: the menu asks (a replayed crease or refine is chosen there as a person would).
    const bool openRelief = pendingOptions_ && (pendingOptions_->action == Action::FeatureLine ||
                                                pendingOptions_->action == Action::Refine || pendingOptions_->action == Action::Align);
    if (!f.closed && (!pendingOptions_ || openRelief) && doc_.hasRelief()) {
      const Rect box = strokeBox(samples);
      pending_ = samples;
      std::vector<Action> open = {Action::FeatureLine, Action::Refine, Action::ReliefBoundary};
      if (doc_.boundarySelection()) open.push_back(Action::Align);  // the selected edge onto the surface drawn on
      menu_.open(open, box, canvasArea(), overModel(samples));
      setStatus("Cross a target: a crease on the relief, its edge heights (drawn from the side), the first piece of a "
                "relief boundary drawn in open strokes, or a tube.");
      return;
    }
    // 3D strokes. With the drawing board up an open stroke is a patch stroke on it; on the
    // model beside a tube or patch, the menu asks whether it is a tube or joins the patch. A
    // replayed patch stroke (a stroke file's, open or closed) goes to the sketcher as drawn,
    // unless a person's stroke would open that menu, whose target the replay then crosses.
    const bool replayedPatch = pendingOptions_ && pendingOptions_->action == Action::PatchStroke;
    const bool open = !f.closed && (!pendingOptions_ || replayedPatch);
    const bool patchMenu = open && !board_ && !(replayedPatch && pendingOptions_->board) && hasPatchStrokeTarget() &&
                           overModel(samples);
    if (patchMenu) {
      const Rect box = strokeBox(samples);
      pending_ = samples;
      menu_.open({Action::PatchStroke}, box, canvasArea(), true);
      setStatus("Cross a target: a tube along the surface, or a surface patch fitted with the strokes near it.");
      return;
    }
    if (replayedPatch || (open && board_)) {
      pending_ = samples;
      fire(Action::PatchStroke);
      return;
    }
    if (!f.closed && !pendingOptions_ && surfaceTube(samples)) return;
    // A replayed crease or refine stroke with no relief yet goes to the sketcher, which says
    // what is missing.
    if (openRelief) {
      pending_ = samples;
      fire(pendingOptions_->action);
      return;
    }
    // An open stroke off the model: it may start a relief boundary drawn in open strokes (the
    // menu asks; a shape needs a closed contour).
    if (!f.closed && !pendingOptions_) {
      pending_ = samples;
      menu_.open({Action::ReliefBoundary}, strokeBox(samples), canvasArea());
      setStatus("An open stroke: cross Relief to start a relief boundary drawn in open strokes (go on from its ends "
                "until they meet); a shape needs a closed contour.");
      return;
    }
    sketch::requireClosedContour(f, strokeIndex_);
  } catch (const Error& e) {
    // A replayed stroke names its place in the session file.
    const FileLoc where = pendingOptions_ ? pendingOptions_->where : FileLoc{};
    report(where.file.empty() ? e.what() : Error(e.message(), where).what());
    pendingOptions_.reset();
    return;
  }
  // 2. The suggestions: blend and cut only over the model, a further contour only after a
  //    shape was drawn.
  std::vector<Action> actions = {Action::Inflate, Action::Sweep, Action::Revolve};
  if (overModel(samples)) actions.push_back(Action::Blend), actions.push_back(Action::Cut);
  if (doc_.lastPrimitive() != blobtree::kNoNode) actions.push_back(Action::Contour);
  // Relief regions (seed 000): a boundary always; bumps once there is a relief to detail.
  actions.push_back(Action::ReliefBoundary);
  if (doc_.hasRelief())
    actions.push_back(Action::SoftBump), actions.push_back(Action::HardBump), actions.push_back(Action::SelectBoundary);
  const Rect box = strokeBox(samples);
  pending_ = samples;
  menu_.open(actions, box, canvasArea());
  setStatus("Cross a target (or tap it) to choose what the contour becomes; tap elsewhere to put it away.");
}

void Modeler::choose(const MenuTarget& t) {
  if (!t.tube) return fire(t.action);
  // The open stroke as a tube along the surface (surface_tube.cpp), as without a relief.
  const std::vector<StrokeSample> samples = pending_;
  menu_.close();
  pending_.clear();
  pendingOptions_.reset();
  if (!surfaceTube(samples)) report("A tube is drawn along the model's surface; this stroke is mostly off it.");
}

void Modeler::fire(Action action) {
  // The stroke with its chosen action goes through the sketcher, as `blot sketch` plays it.
  sketch::SketchStroke s = pendingOptions_.value_or(sketch::SketchStroke{});
  s.points = pending_;
  s.action = action;
  // Drawn while the drawing board is up: on the board; with symmetric strokes on: also
  // mirrored in x = 0 (a replayed stroke that names its own keeps it).
  if (sketch::takesBoard(action) && !s.board) s.board = board_;
  if (symmetric_ && sketch::takesBoard(action) && action != Action::PatchStroke && !s.mirror)
    s.mirror = sketch::DrawingBoard{{0, 0, 0}, {1, 0, 0}};
  if (action != Action::Blend) s.primitive = Action::Inflate;
  if (action == Action::Surface && !s.brush) s.brush = brush_;  // View > Surface brush
  const std::size_t index = strokeIndex_++;
  menu_.close();
  pending_.clear();
  pendingOptions_.reset();
  try {
    sketch::SketchResult r = doc_.sketch(s, index, window_.width(), window_.height(), camera_.camera(), tree_.selected());
    if (r.primitive == blobtree::kNoNode) {  // a piece of a relief boundary drawn in open strokes, an erase
      if (!doc_.tree().contains(tree_.selected())) tree_.select(blobtree::kNoNode);
      setStatus(actionLabel(action) + ": " + r.note + (action == Action::Erase ? " (Undo brings it back)." : "."));
      return;
    }
    tree_.select(r.primitive);
    // A detail stroke selects its detail, so its bars show at once (param_bars.cpp).
    if (r.detail) tree_.selectDetail(*r.detail);
    // No handle under the next stroke (canvas_edit.cpp); an oversketched part keeps its
    // handle, so it can be oversketched again.
    handleHiddenFor_ = action == Action::Oversketch ? blobtree::kNoNode : r.primitive;
    blendBarFor_ = action == Action::Blend ? r.primitive : blobtree::kNoNode;
    setStatus(actionLabel(action) + ": " + std::string(blobtree::nodeTypeName(doc_.tree().node(r.primitive).type)) + " #" +
              std::to_string(r.primitive) + (r.overSurface ? " on the surface" : "") +
              (r.note.empty() ? "" : ", " + r.note) + "." + (r.detail ? " " + selectedDetailHint() : ""));
  } catch (const Error& e) {
    report(e.what());
  }
}

// ---- Actions ------------------------------------------------------------------------------

void Modeler::performNav(NavPart part) {
  // Navigation buttons are pointer gestures (recorded as such), so their actions are not
  // recorded again.
  UiAction a;
  switch (part) {
    case NavPart::Front: a.action = "view", a.text = "front"; break;
    case NavPart::Side: a.action = "view", a.text = "side"; break;
    case NavPart::Top: a.action = "view", a.text = "top"; break;
    case NavPart::Fit: a.action = "view", a.text = "fit"; break;
    case NavPart::Undo: a.action = "undo"; break;
    case NavPart::Redo: a.action = "redo"; break;
    default: return;
  }
  perform(a, false);
}

void Modeler::perform(const UiAction& a, bool record) {
  // While a script runs nothing touches the document: only its cancel gets through.
  if (scriptJob_ && a.action != "cancel-script") {
    report((a.where.file.empty() ? "" : a.where.str() + ": ") + a.action + " is not done while the script " + scriptJob_->path() +
           " runs (cancel it first)");
    return;
  }
  if (record && recorder_) recorder_->ui(a, now());
  try {
    if (a.action == "undo" || a.action == "redo") {
      const bool undo = a.action == "undo";
      if (undo ? !doc_.canUndo() : !doc_.canRedo()) {
        setStatus(undo ? "Nothing to undo." : "Nothing to redo.");
        return;
      }
      menu_.close(), pending_.clear();
      undo ? doc_.undo() : doc_.redo();
      setStatus(undo ? "Undone." : "Redone.");
    } else if (a.action == "view") {
      if (a.text == "front") camera_.standard(StandardView::Front);
      if (a.text == "side") camera_.standard(StandardView::Side);
      if (a.text == "top") camera_.standard(StandardView::Top);
      if (a.text == "fit") camera_.frame(doc_.tree().worldBounds());
      menu_.close(), pending_.clear();
    } else if (a.action == "shading") {
      inkMode_ = a.text == "ink", exactMode_ = a.text == "exact";
      setStatus(inkMode_     ? "Pen-and-ink preview: the drawing follows the model and the view."
                : exactMode_ ? "Exact render: the exact field ray traced, coarse first, refined when the view rests."
                             : "Shaded view.");
    } else if (a.action == "board") {
      placeBoard(a.text);
    } else if (a.action == "brush") {
      brush_ = *sketch::brushFromName(a.text);  // checked when read
      setStatus("Surface brush: " + a.text + " (open strokes over the model).");
    } else if (a.action == "symmetry") {
      symmetric_ = a.text == "on";
      setStatus(symmetric_ ? "Symmetric strokes: each shape drawn is also mirrored in the plane x = 0 (ears, wings, legs)."
                           : "Symmetric strokes off.");
    } else if (a.action == "orbit") {
      camera_.orbit(a.a, a.b);
    } else if (a.action == "zoom") {
      camera_.zoom(a.a);
    } else if (a.action == "open" && python::isScript(a.text)) {
      startScript(a.text, a.where, false);  // its scene comes later (takeScript)
    } else if (a.action == "open") {
      doc_.open(a.text);
      camera_.set(doc_.scene().camera);
      menu_.close(), pending_.clear();
      setStatus(openedMessage());
    } else if (a.action == "cancel-script") {
      cancelScript();
    } else if (a.action == "save") {
      // Scenes are saved as scene files: never over a script (or anything not .json).
      if (a.text.size() < 5 || a.text.compare(a.text.size() - 5, 5, ".json") != 0)
        throw Error("Save writes a scene file: give a .json path, not " + a.text +
                    (doc_.script().empty() ? "" : " (" + doc_.script() + " is a Python script: the scene it made is saved as JSON)"));
      doc_.save(a.text, camera_.camera());
      setStatus("Saved " + a.text + ".");
    } else if (a.action == "new") {
      doc_.reset(blobtree::Scene{}, "");
      camera_.set(doc_.scene().camera);
      menu_.close(), pending_.clear();
      setStatus("New scene.");
    } else if (a.action == "select") {
      doc_.tree().node(a.node);  // throws for an unknown id
      tree_.select(a.node);
      handleHiddenFor_ = blobtree::kNoNode;
    } else if (a.action == "export-mesh" || a.action == "export-image" || a.action == "export-image-transparent" ||
               a.action == "export-ink") {
      exportFile(a);
    } else if (a.action == "stroke-options") {
      pendingOptions_ = a.options;
    } else if (a.action == "set-type") {
      const NodeId nid = changeType(doc_, a.node, *blobtree::nodeTypeFromName(a.text));  // checked when read
      tree_.select(nid);
      handleHiddenFor_ = blobtree::kNoNode;
      setStatus("#" + std::to_string(a.node) + " is now a " + a.text + ", #" + std::to_string(nid) + " (one undo step).");
    } else if (a.action == "set-param" || a.action == "set-name" || a.action == "set-color") {
      applyEdit(doc_, a);
      tree_.select(a.node);
      setStatus("Edited #" + std::to_string(a.node) + ".");
    } else if (a.action == "copy") {
      doc_.tree().node(a.node);  // throws for an unknown id
      clipboard_ = Clipboard{doc_.tree(), a.node};
      setStatus("Copied #" + std::to_string(a.node) + ": Edit > Paste part (Ctrl+V) puts a copy under the pointer.");
    } else if (a.action == "paste") {
      if (!clipboard_) throw Error("nothing to paste: copy a part first (Edit > Copy part, Ctrl+C)");
      const sketch::PasteResult r =
          sketch::pasteCopy(doc_.history(), view::ViewRays(view()), clipboard_->tree, clipboard_->node, {a.a, a.b});
      doc_.changed(r.dirty);
      tree_.select(r.copy);
      handleHiddenFor_ = blobtree::kNoNode;  // its handle drags it where it goes
      setStatus("Pasted #" + std::to_string(r.copy) + (r.onSurface ? " on the surface" : " on the view plane") +
                ": drag its handle to place it (one undo step).");
    } else if (a.action == "select-detail") {
      blobtree::reliefDetail(doc_.tree(), a.detail);  // throws for one the relief lacks
      tree_.selectDetail(a.detail);
      setStatus(selectedDetailHint());
    } else if (a.action == "set-detail") {
      applyEdit(doc_, a);
      tree_.selectDetail(a.detail);
      setStatus("Edited the " + blobtree::detailLabel(a.detail) + " of relief #" + std::to_string(a.node) + ".");
    } else if (a.action == "delete-detail") {
      applyEdit(doc_, a);
      tree_.select(a.node);
      setStatus("Deleted the " + blobtree::detailLabel(a.detail) + " of relief #" + std::to_string(a.node) + " (one undo step).");
    }
  } catch (const Error& e) {
    // An action from a session file names its place in the file.
    const std::string where = a.where.file.empty() ? "" : a.where.str() + ": ";
    report(where + (a.where.file.empty() ? e.what() : e.message()));
  }
}

void Modeler::keyboard() {
  // Accelerators, only when no text field has the keyboard.
  ImGuiIO& io = ImGui::GetIO();
  auto pressed = [](int key) { return ImGui::IsKeyPressed(key, false); };
  UiAction a;
  // While a script runs, Escape cancels it (as its Cancel button); no other key does anything.
  if (scriptJob_) {
    if (pressed(GLFW_KEY_ESCAPE) && !scriptJob_->cancelling()) a.action = "cancel-script", perform(a);
    return;
  }
  if (io.WantCaptureKeyboard) return;
  if (io.KeyCtrl && pressed(GLFW_KEY_Z)) a.action = io.KeyShift ? "redo" : "undo";
  else if (io.KeyCtrl && pressed(GLFW_KEY_Y)) a.action = "redo";
  else if (io.KeyCtrl && pressed(GLFW_KEY_S)) saveCommand(false);
  else if (io.KeyCtrl && pressed(GLFW_KEY_C) && tree_.selected() != blobtree::kNoNode) a.action = "copy", a.node = tree_.selected();
  else if (io.KeyCtrl && pressed(GLFW_KEY_V) && clipboard_) {
    // Under the pointer when it is on the canvas, else at the canvas's centre.
    const P2 at = canvasArea().contains(pointer_) ? pointer_ : canvasArea().center();
    a.action = "paste", a.a = at.x, a.b = at.y;
  }
  else if (io.KeyCtrl && pressed(GLFW_KEY_O)) fileDialog_ = true, fileDialogSave_ = false, fileDialogExport_.clear();
  else if (io.KeyCtrl) return;
  else if (pressed(GLFW_KEY_1) || pressed(GLFW_KEY_KP_1)) a.action = "view", a.text = "front";
  else if (pressed(GLFW_KEY_3) || pressed(GLFW_KEY_KP_3)) a.action = "view", a.text = "side";
  else if (pressed(GLFW_KEY_7) || pressed(GLFW_KEY_KP_7)) a.action = "view", a.text = "top";
  else if (pressed(GLFW_KEY_F) || pressed(GLFW_KEY_HOME)) a.action = "view", a.text = "fit";
  else if ((pressed(GLFW_KEY_DELETE) || pressed(GLFW_KEY_BACKSPACE)) && tree_.detail(doc_.tree())) {
    a.detail = *tree_.detail(doc_.tree());
    a.action = "delete-detail", a.node = a.detail.relief;
  } else if (pressed(GLFW_KEY_I)) a.action = "shading", a.text = inkMode_ ? "shaded" : "ink";
  else if (pressed(GLFW_KEY_E)) a.action = "shading", a.text = exactMode_ ? "shaded" : "exact";
  else if (pressed(GLFW_KEY_B)) a.action = "board", a.text = board_ ? "off" : "view";
  else if (pressed(GLFW_KEY_M)) a.action = "symmetry", a.text = symmetric_ ? "off" : "on";
  else if (pressed(GLFW_KEY_LEFT)) a.action = "orbit", a.a = -0.2618;
  else if (pressed(GLFW_KEY_RIGHT)) a.action = "orbit", a.a = 0.2618;
  else if (pressed(GLFW_KEY_UP)) a.action = "orbit", a.b = -0.2618;
  else if (pressed(GLFW_KEY_DOWN)) a.action = "orbit", a.b = 0.2618;
  else if (pressed(GLFW_KEY_EQUAL) || pressed(GLFW_KEY_KP_ADD)) a.action = "zoom", a.a = 1.25;
  else if (pressed(GLFW_KEY_MINUS) || pressed(GLFW_KEY_KP_SUBTRACT)) a.action = "zoom", a.a = 0.8;
  else if (pressed(GLFW_KEY_ESCAPE) && menu_.isOpen()) {
    menu_.close(), pending_.clear(), pendingOptions_.reset();
    setStatus("Stroke put away.");
  }
  if (!a.action.empty()) perform(a);
}

// ---- Scene scripts ------------------------------------------------------------------------

void Modeler::startScript(const std::string& path, const FileLoc& where, bool atStart) {
  if (scriptJob_) throw Error("the script " + scriptJob_->path() + " is running: one script at a time");
  // A gesture in progress ends here: a drag keeps what it did so far; the rest of the
  // gesture goes nowhere.
  if (owner_ == Owner::Handle) endDrag(gesture_);
  if (owner_ != Owner::None && owner_ != Owner::ImGui) owner_ = Owner::Blocked;
  gesture_.clear();
  menu_.close(), pending_.clear(), pendingOptions_.reset();
  scriptJob_ = std::make_unique<ScriptJob>(path, opt_.scriptTimeout, [] { Window::wake(); });
  scriptAtStart_ = atStart, scriptWhere_ = where, scriptFrame_ = frames_;
  setStatus("Running the Python script " + path + " (Escape or Cancel stops it)...");
}

void Modeler::cancelScript() {
  if (!scriptJob_) return setStatus("No script is running: there is nothing to cancel.");
  scriptJob_->cancel();
  setStatus("Stopping the script " + scriptJob_->path() + "...");
}

void Modeler::takeScript() {
  // Not in the frame it started in: a cancel that follows the open (a replay's next event)
  // always finds it running, however fast the script is.
  if (!scriptJob_ || !scriptJob_->finished() || scriptFrame_ == frames_) return;
  ScriptJob::Outcome r = scriptJob_->take();
  const std::string path = scriptJob_->path();
  const bool atStart = scriptAtStart_;
  const std::string where = scriptWhere_.file.empty() ? "" : scriptWhere_.str() + ": ";
  scriptJob_.reset();
  if (r.scene) {
    doc_.openScript(std::move(*r.scene), path);
    // A replayed session keeps its own start view; the recording's view is the scene's.
    if (!(atStart && session_)) camera_.set(doc_.scene().camera);
    if (atStart && recorder_ && recorder_->size() == 0)
      recorder_->setView(view::View{window_.width(), window_.height(), camera_.camera()});
    setStatus(openedMessage());
    if (opt_.batch()) std::printf("blot: ran the script %s: %zu nodes\n", path.c_str(), doc_.tree().size()), std::fflush(stdout);
    return;
  }
  // The document is as it was. A cancel is what the person asked for, not a failure.
  const std::string msg = where + r.error->what();
  if (r.cancelled) {
    setStatus(msg);
    if (opt_.batch()) std::fprintf(stderr, "blot: %s\n", msg.c_str());
    return;
  }
  report(msg);
  // A batch run whose own scene (the command line's) fails writes nothing and plays nothing.
  if (atStart && opt_.batch()) {
    finishFrames_ = -1000000, replayDone_ = true;
    if (!opt_.stay) done_ = true;
  }
}

// ---- Meshing ------------------------------------------------------------------------------

void Modeler::requestMesh() {
  bool full = false;
  Box3 dirty = doc_.takeDirty(full);
  if (!full && dirty.isEmpty()) return;
  requestedGeneration_ = worker_.request(doc_.tree(), dirty, full);
}

void Modeler::takeMesh() {
  std::optional<MeshResult> r = worker_.take();
  if (!r) return;
  // Results come newest first; an older one than shown cannot arrive, but be safe.
  if (r->generation < shownGeneration_) return;
  shownGeneration_ = r->generation;
  if (!r->error.empty()) {
    report("meshing failed: " + r->error);
    return;
  }
  meshView_.apply(*r->pieces);  // every finished mesh comes with its changed bricks
  shownMesh_ = r->mesh;
  shownMeshGeneration_ = r->preview ? 0 : r->generation;
  meshBounds_ = r->bounds;
  triangles_ = r->mesh->triangleCount();
  meshMs_ = r->milliseconds;
  meshIncremental_ = r->incremental;
}

}  // namespace blot::app::gui
