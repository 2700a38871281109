// Session replay: the session's events go into the same InputQueue as live pointer events,
// as fast as frames go, but each step waits until what it depends on has settled — the
// queue drained, no gesture in progress, the mesh worker idle, a scene script that an
// "open" runs finished — so a replay does the same thing on a fast or a slow machine. A
// "stroke" event is drawn as pointer events; its action is then chosen as a person would,
// by a drag across that action's target in the menu.
#include <algorithm>
#include <cstdio>

#include "modeler.h"

namespace blot::app::gui {

void Modeler::pushStroke(const std::vector<sketch::StrokeSample>& points) {
  // The stroke's own time stamps, from now on the session clock.
  using K = PointerEvent::Kind;
  const double t0 = now() - points.front().t_ms;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    queue_.push({i == 0 ? K::Press : K::Move, p.x, p.y, t0 + p.t_ms, 0});
  }
  const auto& last = points.back();
  queue_.push({K::Release, last.x, last.y, t0 + last.t_ms, 0});
}

void Modeler::pushCrossing(const MenuTarget& t) {
  // A short horizontal drag through the middle of the target line, left to right.
  using K = PointerEvent::Kind;
  const double y = 0.5 * (t.lineA.y + t.lineB.y), x0 = t.lineA.x - 36, x1 = t.lineA.x + 28;
  double tm = std::max(now(), pending_.empty() ? 0.0 : pending_.back().t_ms + 150);
  queue_.push({K::Press, x0, y, tm, 0});
  for (double x = x0 + 8; x < x1; x += 8) queue_.push({K::Move, x, y, tm += 8, 0});
  queue_.push({K::Move, x1, y, tm += 8, 0});
  queue_.push({K::Release, x1, y, tm += 8, 0});
}

void Modeler::replayStep() {
  if (!session_ || replayDone_) return;
  // A script that runs (opened at start or by an "open") holds the replay until it has
  // finished or failed; only a "cancel-script" next is done while it runs, as the person
  // pressed Cancel then.
  if (scriptJob_) {
    if (phase_ == ReplayPhase::Idle && next_ < session_->events.size() && session_->events[next_].kind == SessionEvent::Kind::Ui &&
        session_->events[next_].ui.action == "cancel-script" && queue_.empty()) {
      perform(session_->events[next_].ui);
      if (++next_ >= session_->events.size()) replayDone_ = true;
    }
    return;
  }
  // The previous step's events are handled first; a step that needs the gesture to be over
  // (a menu choice, a UI action, a new stroke) also waits for that.
  if (!queue_.empty()) return;
  if (phase_ != ReplayPhase::Idle && owner_ != Owner::None) return;
  const auto settled = [&] { return worker_.idle() && shownGeneration_ == requestedGeneration_; };
  switch (phase_) {
    case ReplayPhase::StrokeDrawn: {
      // The stroke was released: choose its action in the menu.
      const SessionEvent& ev = session_->events[next_];
      const MenuTarget* t = menu_.isOpen() ? menu_.find(ev.stroke.action) : nullptr;
      if (menu_.isOpen() && !t) {
        std::string offered;
        for (const MenuTarget& m : menu_.targets()) offered += (offered.empty() ? "" : ", ") + std::string(sketch::actionName(m.action));
        report(ev.where.str() + ": the menu offers " + offered + ", not \"" + std::string(sketch::actionName(ev.stroke.action)) +
               "\"" + (ev.stroke.action == sketch::Action::Blend || ev.stroke.action == sketch::Action::Cut
                           ? " (blend and cut need the stroke drawn over the model)"
                           : ""));
        menu_.close(), pending_.clear(), pendingOptions_.reset();
      }
      if (t) {
        pushCrossing(*t);
        phase_ = ReplayPhase::Choosing;
        return;
      }
      // No menu: finishStroke reported why (an open stroke, a crossing, ...).
      phase_ = ReplayPhase::Idle;
      ++next_;
      break;
    }
    case ReplayPhase::Choosing:
      phase_ = ReplayPhase::Idle;
      ++next_;
      break;
    case ReplayPhase::Idle: break;
  }
  if (next_ >= session_->events.size()) {
    replayDone_ = true;
    return;
  }
  const SessionEvent& ev = session_->events[next_];
  switch (ev.kind) {
    case SessionEvent::Kind::Pointer:
      // A press starts a gesture that may need the model: wait for the mesh. The moves and
      // the release of a gesture follow without waiting.
      if (ev.pointer.kind == PointerEvent::Kind::Press && (!settled() || owner_ != Owner::None)) return;
      while (next_ < session_->events.size() && session_->events[next_].kind == SessionEvent::Kind::Pointer) {
        const PointerEvent& p = session_->events[next_].pointer;
        if (p.kind == PointerEvent::Kind::Press && !queue_.empty()) break;
        queue_.push(p);
        ++next_;
        if (p.kind == PointerEvent::Kind::Release) break;
      }
      break;
    case SessionEvent::Kind::Ui:
      // An action done while the pointer was down (a key while dragging) does not wait for
      // the gesture to end: it happens inside it, as it did.
      if (!ev.duringGesture && (!settled() || owner_ != Owner::None)) return;
      perform(ev.ui);
      ++next_;
      break;
    case SessionEvent::Kind::Stroke:
      if (!settled() || owner_ != Owner::None) return;
      if (ev.stroke.points.empty()) {
        report(ev.where.str() + ": the stroke has no points");
        ++next_;
        break;
      }
      // A stroke is drawn on the canvas: one that starts over a panel or the navigation
      // column would be a click there instead.
      if (const P2 p0{ev.stroke.points.front().x, ev.stroke.points.front().y}; !canvasArea().contains(p0)) {
        const Rect c = canvasArea();
        const char* over = p0.x < 0 || p0.y < 0 || p0.x > window_.width() || p0.y > window_.height() ? "outside the window"
                           : p0.y < c.y0                                                          ? "the menu bar"
                           : p0.y > c.y1                                                          ? "the status line"
                           : p0.x < c.x0                                                          ? "the tree panel"
                                                                                                  : "the navigation column";
        report(ev.where.str() + ": the stroke starts at (" + json::formatNumber(p0.x) + ", " + json::formatNumber(p0.y) + "), over " +
               over + ", not on the canvas (x " + json::formatNumber(c.x0) + " to " + json::formatNumber(c.x1) + ", y " +
               json::formatNumber(c.y0) + " to " + json::formatNumber(c.y1) + " in this " + std::to_string(window_.width()) + "x" +
               std::to_string(window_.height()) + " window)");
        ++next_;
        break;
      }
      {
        // The options the stroke file gives (name, colour, placement, ...) go with it, as if
        // set in a panel (a UI action, recorded as such); then it is drawn.
        UiAction opts;
        opts.action = "stroke-options";
        opts.options = ev.stroke;
        opts.options.points.clear();
        opts.optionsJson = ev.strokeJson;
        opts.optionsJson.object.erase(
            std::remove_if(opts.optionsJson.object.begin(), opts.optionsJson.object.end(),
                           [](const auto& kv) { return kv.first == "points"; }),
            opts.optionsJson.object.end());
        opts.where = ev.where;
        perform(opts);
      }
      // A stroke file's per-stroke camera: the person orbited to it before drawing (and it
      // stays, as in blot sketch).
      if (ev.stroke.camera) camera_.set(*ev.stroke.camera);
      pushStroke(ev.stroke.points);
      phase_ = ReplayPhase::StrokeDrawn;
      break;
  }
  if (next_ >= session_->events.size() && phase_ == ReplayPhase::Idle) replayDone_ = true;
}

}  // namespace blot::app::gui
