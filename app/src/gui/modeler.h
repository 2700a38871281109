// The interactive modeler (issue 7): one window, one pointer. The frame loop takes the
// frame's pointer events from the InputQueue (live GLFW callbacks or a replayed session),
// routes each gesture to its owner — a Dear ImGui panel, the navigation column, the
// crossing menu, or the canvas where strokes are drawn — draws the mesh the worker made
// last, then the panels, and hands edits to the mesh worker.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "blot/sketch/gestures.h"
#include "blot/view/surface_query.h"
#include "crossing_menu.h"
#include "exact_preview.h"
#include "ink_preview.h"
#include "document.h"
#include "input.h"
#include "mesh_view.h"
#include "mesh_worker.h"
#include "nav_widgets.h"
#include "options.h"
#include "recovery.h"
#include "script_job.h"
#include "session.h"
#include "tree_panel.h"
#include "view_camera.h"
#include "window.h"

struct ImDrawList;

namespace blot::app::gui {

class Modeler {
 public:
  // `session`: the parsed --replay file (checked before the window opens).
  Modeler(const ModelerOptions& options, std::optional<Session> session);
  ~Modeler();

  // Runs until the window closes or, in batch mode, the replay and outputs are done.
  // Returns the exit status (1 if a replayed action or an output failed).
  int run();

 private:
  // Blocked: a gesture that was in progress when a script started; its rest goes nowhere.
  enum class Owner { None, ImGui, Nav, Menu, Handle, Canvas, Blocked };

  // Frame steps (modeler.cpp).
  void frame();
  void handle(const PointerEvent& e, bool imguiHovered, double& imguiWheel);
  void finishStroke(const std::vector<sketch::StrokeSample>& samples);
  void fire(sketch::Action action);
  // A menu target chosen: its action, or the tube of an open stroke.
  void choose(const MenuTarget& target);
  void perform(const UiAction& a, bool record = true);
  // Scene scripts (modeler.cpp): run off the UI thread (script_job.h); while one runs, input
  // goes nowhere but its Cancel, and the replay waits. `where`: the session action, if any.
  void startScript(const std::string& path, const FileLoc& where, bool atStart);
  void takeScript();  // applies a finished script's scene, or reports its error or cancel
  void cancelScript();
  void performNav(NavPart part);
  void keyboard();
  void takeMesh();
  void requestMesh();
  bool batchDone() const;
  void finish();
  void screenshot(const std::string& path);
  void setStatus(const std::string& msg, bool error = false);
  std::string openedMessage() const;  // the status after opening a scene file or a script
  void report(const std::string& msg);  // an error: status line, and stderr in batch mode
  double now() const { return 1000 * window_.time(); }
  Rect canvasArea() const;
  bool overModel(const std::vector<sketch::StrokeSample>& samples) const;

  // Canvas edits (canvas_edit.cpp): tap to select, the move handle, scribble to delete.
  view::View view() const;  // the window and the current camera
  // What is under the pen in the current tree (surface_query.h): built on first use after a
  // change of the tree and kept while it stays the same, for taps, scribbles, strokes over
  // the model and surface strokes alike.
  const view::SurfaceQuery& surface() const;
  std::vector<NodeId> pickAt(const std::vector<P2>& pixels) const;  // primitives hit, in order
  void tapSelect(P2 p);
  // The cutter (a primitive under a difference's second or later child) of a hole tapped
  // at p: the ray looks through material the cutter removed, or hits the cutter's wall.
  // `hitDistance` is the model's first hit along the ray (infinity for none).
  NodeId cutterAt(P2 p, double hitDistance) const;
  bool scribbleDelete(const std::vector<sketch::StrokeSample>& samples);
  std::optional<P2> handlePos() const;
  enum class HandlePart { None, Move, Rotate, Scale, Bar };
  // A parameter bar under the handle (param_bars.cpp): a node's size, or its blend's strength.
  struct ParamBar {
    NodeId node = blobtree::kNoNode;
    std::string key;  // scene-file parameter key (of the detail's entry, for a detail's bar)
    double value = 0; // at the press (or now, when drawn)
    Rect box;         // window pixels
    bool toRicci = false;  // a plain blend's strength: the drag first makes it a Ricci blend (n = 1)
    double max = 1e300;    // the parameter's largest valid value (its ParamSpec's)
    std::optional<blobtree::ReliefDetailRef> detail = std::nullopt;  // a relief detail's value or width
  };
  std::vector<ParamBar> paramBars() const;
  static std::vector<ParamBar> atFoot(std::vector<ParamBar> bars, const Rect& canvas);  // side by side, centred at the canvas's foot
  static double barValue(const ParamBar& bar, double dxPx);
  void dragBar(P2 p);
  void drawParamBars(ImDrawList* dl) const;
  // The selected relief detail's curve in window pixels (on the relief's surface; a refine
  // profile in its side plane), empty when none is selected or the relief has been moved.
  std::vector<P2> detailOnScreen() const;
  void drawDetail(ImDrawList* dl) const;
  void drawBoundarySelection(ImDrawList* dl) const;  // the selected relief boundary, purple
  std::string selectedDetailHint() const;  // the status line for a selected detail
  HandlePart handleHit(P2 p) const;
  void beginDrag(P2 p, HandlePart part);
  blobtree::Transform dragTransform(P2 p) const;  // the node's transform for the pointer at p
  void moveDrag(P2 p);
  void endDrag(const std::vector<sketch::StrokeSample>& gesture);
  void drawHandle(ImDrawList* dl) const;
  // A drag's edit failed: its undo group is cancelled (the tree as before the press), the
  // model re-meshed, the error shown; the rest of the drag does nothing.
  void abandonDrag(const Error& e);

  // Oversketching (oversketch.cpp): an open stroke from and to the selected sketch
  // primitive's contour replaces that stretch of it. False when it does not apply.
  bool oversketch(const std::vector<sketch::StrokeSample>& samples);

  // Surface strokes (surface_tube.cpp): an open stroke over the model lays the surface brush
  // along it (the sketcher's surface action). False when the stroke is mostly off the model.
  bool surfaceTube(const std::vector<sketch::StrokeSample>& samples);
  // The drawing board (drawing_board.cpp): placed through the surface point under the
  // canvas centre (else the model's centre), facing the view or along a standard view, or
  // put away ("off"); drawn under the strokes. Open strokes drawn while it is up are patch
  // strokes on it.
  void placeBoard(const std::string& how);
  void drawBoard(ImDrawList* dl) const;
  // Whether the tree holds a tube or patch that an open patch stroke could join.
  bool hasPatchStrokeTarget() const;

  // The live pen-and-ink preview (ink_preview.h; drawn in modeler_ui.cpp).
  InkPreview::Key inkKey() const;
  void updateInk();
  bool drawInkCanvas();  // the ink drawing instead of the mesh, when it is up to date
  // The progressive exact render (exact_preview.h; exact_canvas.cpp), keyed as the ink one.
  void updateExact();
  bool drawExactCanvas();  // the exact image instead of the mesh, when there is one

  // File > Export (export.cpp): export-mesh, export-image, export-ink. Throws blot::Error.
  void exportFile(const UiAction& a);

  // Start-up: the recovery file (modeler.cpp).
  void startRecovery();
  // Restores orphan i of recovery_; false (reported, the file kept aside) when unreadable.
  bool recoverOrphan(std::size_t i);
  void recoverNewest();  // --recover

  // Panels (modeler_ui.cpp).
  void drawUi();
  void drawMenuBar();
  void drawFileDialog();
  // File > Save (`saveAs` false) and Save as: a scene with a file saves to it; one without
  // (new, or made by a .py script) opens the dialog on a .json path and says why.
  void saveCommand(bool saveAs);
  void drawRecoveryPrompt();
  void drawScriptModal();  // "Running scene.py... (N s)" with Cancel
  void drawStatusBar();
  void drawOverlay();

  // Replay (replay.cpp): feeds the session's next events when the input is drained.
  void replayStep();
  void pushStroke(const std::vector<sketch::StrokeSample>& points);
  void pushCrossing(const MenuTarget& t);

  ModelerOptions opt_;
  InputQueue queue_;
  Window window_;
  MeshView meshView_;
  MeshWorker worker_;
  Document doc_;
  mutable std::unique_ptr<view::SurfaceQuery> surface_;
  mutable std::shared_ptr<const void> surfaceOf_;  // the root's derived data surface_ was built for
  ViewCamera camera_;
  NavWidgets nav_;
  CrossingMenu menu_;
  TreePanel tree_;
  Recovery recovery_;
  std::optional<SessionRecorder> recorder_;

  // Replay state.
  std::optional<Session> session_;
  std::size_t next_ = 0;
  enum class ReplayPhase { Idle, StrokeDrawn, Choosing } phase_ = ReplayPhase::Idle;
  bool replayDone_ = true;

  // The gesture in progress.
  Owner owner_ = Owner::None;
  std::vector<sketch::StrokeSample> gesture_;
  bool menuFired_ = false;
  P2 pointer_{-1e9, -1e9};

  // A closed stroke waiting for the menu's choice, and options a replayed stroke carries.
  std::vector<sketch::StrokeSample> pending_;
  std::optional<sketch::SketchStroke> pendingOptions_;
  std::size_t strokeIndex_ = 0;
  std::optional<sketch::DrawingBoard> board_;
  bool symmetric_ = false;  // View > Symmetric strokes: each shape also mirrored in x = 0
  sketch::Brush brush_ = sketch::Brush::Tube;  // View > Surface brush: what surface strokes lay
  // Edit > Copy part: the model as it was and the part copied (pasted from this snapshot, so
  // later edits or a deletion of the original do not change what is pasted).
  struct Clipboard {
    blobtree::Tree tree;
    NodeId node = blobtree::kNoNode;
  };
  std::optional<Clipboard> clipboard_;

  // The drag of the move handle in progress.
  struct Drag {
    HandlePart part = HandlePart::None;
    ParamBar bar;                       // HandlePart::Bar: the bar dragged
    NodeId node = blobtree::kNoNode;
    P2 start, centrePx;                 // the press; the handle's centre on screen
    blobtree::Vec3 anchor;              // the world point that follows the pointer
    blobtree::Transform t0;             // the node's transform at the press
    blobtree::Mat3 worldToParent;       // world deltas into the node's parent frame
    blobtree::Vec3 anchorParent;        // the anchor in the parent frame (rotation/scale centre)
    blobtree::Vec3 viewAxisParent;      // towards the viewer, in the parent frame
    bool open = false, moved = false;   // the undo group is open; the node moved
    bool failed = false;                // an edit failed: the drag was taken back, later moves do nothing
  } drag_;
  // A part selected by sketching it shows no handle (the next stroke may start there); a
  // tap or the tree panel shows it.
  NodeId handleHiddenFor_ = blobtree::kNoNode;
  // The part a blend stroke just made: its blend's strength bar shows at once (param_bars.cpp).
  NodeId blendBarFor_ = blobtree::kNoNode;

  // The pen-and-ink preview: on or off, and the drawings.
  bool inkMode_ = false;
  InkPreview ink_;
  // The exact render: on or off, the renders and their texture.
  bool exactMode_ = false;
  ExactPreview exact_;
  GLuint exactTexture_ = 0;
  std::optional<ExactPreview::Key> exactAnnounced_;  // of the last full render announced

  // What is shown.
  std::shared_ptr<const polygonize::Mesh> shownMesh_;
  blobtree::Box3 meshBounds_;
  std::size_t triangles_ = 0;
  double meshMs_ = 0;
  bool meshIncremental_ = false;
  std::uint64_t shownGeneration_ = 0, requestedGeneration_ = 0;
  std::uint64_t shownMeshGeneration_ = 0;  // the request shownMesh_ fully answers (0: a coarse preview)
  std::string status_;
  bool statusError_ = false;
  std::string lastTitle_;

  // Panels.
  double menuBarHeight_ = 24, statusHeight_ = 30, panelWidth_ = 224;
  bool fileDialog_ = false, fileDialogSave_ = false;
  std::string fileDialogExport_;  // an export-* action: the dialog names its file
  std::string fileDialogPath_;
  bool recoveryPrompt_ = false;

  // The scene script running (one at a time: one interpreter per process), and what
  // opened it: the command line (at start) or an action (its place in a session file).
  // Declared after the window: its thread wakes the window's event loop when it ends.
  std::unique_ptr<ScriptJob> scriptJob_;
  bool scriptAtStart_ = false;
  FileLoc scriptWhere_;
  std::uint64_t scriptFrame_ = 0, frames_ = 0;  // the frame it started in; frames drawn

  // Exit.
  int finishFrames_ = 0;
  int failures_ = 0;
  bool done_ = false;
};

}  // namespace blot::app::gui
