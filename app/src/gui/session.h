// Sessions (docs/session-format.md): what a person did in the modeler, to record and replay
// without a person. A session extends the stroke-file format (docs/stroke-format.md):
//
//   {"format": "blot-session", "version": 1,
//    "view": {"width": 1280, "height": 800, "camera": {...as in scenes...}},
//    "events": [{"type": "press", "x": 612, "y": 300, "t": 0}, {"type": "move", ...},
//               {"type": "release", ...}, {"type": "wheel", "x": .., "y": .., "notches": 1},
//               {"type": "ui", "action": "undo"},
//               {"type": "stroke", "stroke": {...a stroke object of a stroke file...}}]}
//
// Pointer events are window pixels (origin top left, y down) and milliseconds; UI actions
// are what the panels, menus and keys did; a "stroke" event is drawn as pointer events and
// its action chosen in the crossing menu, as a person would. A plain stroke file is a valid
// session: each of its strokes is one "stroke" event. A recording holds pointer events and
// UI actions only: a replayed "stroke" event is recorded as the "stroke-options" action
// (its name, colour, placement) followed by the pointer events that drew and chose it.
#pragma once

#include <string>
#include <vector>

#include "blot/blobtree/json.h"
#include "blot/blobtree/node.h"
#include "blot/blobtree/relief_detail.h"
#include "blot/sketch/stroke_file.h"
#include "input.h"

namespace blot::app::gui {

inline constexpr int kSessionVersion = 1;

// One UI action (a menu item, a panel edit, a key accelerator).
struct UiAction {
  std::string action;      // see kUiActions in session.cpp and docs/session-format.md
  std::string text;        // view: front|side|top|fit; open/save: path; set-param, set-detail: key; set-name: name
  blobtree::NodeId node = blobtree::kNoNode;  // select, set-*
  json::Value value;       // set-param: a number or [x, y, z]; set-color: [r, g, b]
  double a = 0, b = 0;     // orbit: yaw, pitch (radians); zoom: factor
  blobtree::ReliefDetailRef detail;  // select-detail, set-detail, delete-detail (its relief is `node`)
  // stroke-options: the options the next stroke takes (name, colour, placement, ...), as
  // set in a panel; its points are not used and its action is only what was meant.
  sketch::SketchStroke options;
  json::Value optionsJson;
  FileLoc where;           // in the session file, for errors
};

struct SessionEvent {
  enum class Kind : std::uint8_t { Pointer, Ui, Stroke };
  Kind kind = Kind::Pointer;
  double t_ms = 0;
  PointerEvent pointer;        // Pointer
  UiAction ui;                 // Ui
  sketch::SketchStroke stroke; // Stroke (its action is chosen in the menu)
  json::Value strokeJson;      // Stroke: the stroke object, to record it again
  bool duringGesture = false;  // Ui: done while the pointer was down (a key while dragging)
  FileLoc where;
};

struct Session {
  view::View view;
  std::vector<SessionEvent> events;
  // Located notes on what the reader completed (a gesture the file ends inside is ended
  // with a release at its last position); printed as warnings before the replay.
  std::vector<std::string> warnings;
};

// Reads a session or a stroke file (by its "format"). Throws blot::Error at the location of
// the first problem; nothing is replayed from a file that fails. A gesture is a press, moves
// and a release: a press or a stroke while the pointer is down is an error; a UI action then
// (a key pressed while dragging) is done at once, inside the gesture.
Session parseSession(std::string_view text, const std::string& file);
Session loadSession(const std::string& path);

// Records a session as it happens. The whole recording is rewritten atomically by flush(),
// and by stream() every few seconds while events come, so the file on disk is always a
// complete session up to its last write.
class SessionRecorder {
 public:
  SessionRecorder(std::string path, const view::View& view);
  void pointer(const PointerEvent& e);
  void ui(const UiAction& a, double t_ms);
  void setView(const view::View& v) { view_ = v; }
  void flush();  // throws blot::Error
  // Flushes when events came since the last write and `intervalSeconds` have passed since
  // it (`nowSeconds` on any clock that does not go back). Returns whether it wrote.
  bool stream(double nowSeconds, double intervalSeconds = 2);
  std::size_t size() const { return events_.array.size(); }
  const std::string& path() const { return path_; }

 private:
  double time(double t_ms);  // recorded times never go back

  std::string path_;
  view::View view_;
  double lastT_ = 0;
  json::Value events_ = json::Value::makeArray();
  std::size_t writtenEvents_ = 0;
  double lastWrite_ = -1e300;
};

// The JSON stroke object of a stroke (as a stroke file writes it).
json::Value strokeToJson(const sketch::SketchStroke& s);

}  // namespace blot::app::gui
