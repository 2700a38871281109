// The modeler's panels (Dear ImGui) and its on-canvas overlay (strokes, crossing menu,
// navigation column), drawn each frame.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <cstdio>
#include <filesystem>

#include "modeler.h"

namespace blot::app::gui {

void Modeler::drawUi() {
  // While a script runs the panels are shown but take no input (its modal has the pointer).
  const bool scripting = scriptJob_ != nullptr;
  if (scripting) ImGui::BeginDisabled();
  drawMenuBar();
  const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                 ImGuiWindowFlags_NoSavedSettings;
  const float w = float(window_.width()), h = float(window_.height());
  // The tree panel at the left edge.
  ImGui::SetNextWindowPos(ImVec2(0, float(menuBarHeight_)));
  ImGui::SetNextWindowSize(ImVec2(float(panelWidth_), h - float(menuBarHeight_ + statusHeight_)));
  ImGui::SetNextWindowBgAlpha(0.88f);
  if (ImGui::Begin("Model", nullptr, fixed)) {
    tree_.draw(doc_,
               [this](const UiAction& a) {
                 if (a.action == "select") handleHiddenFor_ = blobtree::kNoNode;  // a chosen part shows its handle
                 if (recorder_) recorder_->ui(a, now());
               },
               [this](const std::string& m) { report(m); });
  }
  ImGui::End();
  (void)w;
  drawStatusBar();
  drawFileDialog();
  if (scripting) ImGui::EndDisabled();
  // The recovery prompt waits for the script (both would replace the document).
  if (!scripting) drawRecoveryPrompt();
  drawScriptModal();
  drawOverlay();
}

void Modeler::drawScriptModal() {
  const char* id = "Scene script";
  const bool running = scriptJob_ != nullptr;
  if (running && !ImGui::IsPopupOpen(id)) ImGui::OpenPopup(id);
  if (!ImGui::IsPopupOpen(id)) return;
  ImGui::SetNextWindowPos(ImVec2(float(window_.width()) * 0.5f, float(window_.height()) * 0.4f), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSizeConstraints(ImVec2(280, 0), ImVec2(1e6f, 1e6f));
  if (!ImGui::BeginPopupModal(id, nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoMove |
                                               ImGuiWindowFlags_NoSavedSettings))
    return;
  if (!running) {
    ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
    return;
  }
  const std::string name = std::filesystem::path(scriptJob_->path()).filename().string();
  const int seconds = int(scriptJob_->seconds());
  if (scriptJob_->cancelling()) {
    ImGui::Text("Stopping %s... (%d s)", name.c_str(), seconds);
    ImGui::TextDisabled("Python stops between bytecodes: a long call into C ends first.");
  } else {
    ImGui::Text("Running %s... (%d s)", name.c_str(), seconds);
    if (opt_.scriptTimeout > 0) ImGui::TextDisabled("It is stopped after %g s (--timeout).", opt_.scriptTimeout);
  }
  ImGui::BeginDisabled(scriptJob_->cancelling());
  if (ImGui::Button("Cancel", ImVec2(120, 36))) {
    UiAction a;
    a.action = "cancel-script";
    perform(a);
  }
  ImGui::EndDisabled();
  ImGui::EndPopup();
}

void Modeler::drawMenuBar() {
  if (!ImGui::BeginMainMenuBar()) return;
  menuBarHeight_ = ImGui::GetWindowSize().y;
  UiAction a;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("New")) a.action = "new";
    if (ImGui::MenuItem("Open...", "Ctrl+O")) fileDialog_ = true, fileDialogSave_ = false, fileDialogExport_.clear(), fileDialogPath_ = doc_.path();
    if (ImGui::MenuItem("Save", "Ctrl+S", false, true)) saveCommand(false);
    if (ImGui::MenuItem("Save as...")) saveCommand(true);
    ImGui::Separator();
    // Exports from the current view (export.cpp); the dialog takes the file name.
    const bool model = !doc_.tree().empty();
    auto exportItem = [&](const char* label, const char* action, const char* ext) {
      if (!ImGui::MenuItem(label, nullptr, false, model)) return;
      fileDialog_ = true, fileDialogSave_ = true, fileDialogExport_ = action;
      const std::string& named = doc_.path().empty() ? doc_.script() : doc_.path();
      std::string stem = named.empty() ? "model" : std::filesystem::path(named).stem().string();
      fileDialogPath_ = stem + ext;
    };
    exportItem("Export mesh...", "export-mesh", ".ply");
    exportItem("Export image...", "export-image", ".png");
    exportItem("Export image, transparent background...", "export-image-transparent", ".png");
    exportItem("Export pen and ink...", "export-ink", ".svg");
    ImGui::Separator();
    if (ImGui::MenuItem("Quit")) window_.requestClose();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    if (ImGui::MenuItem("Undo", "Ctrl+Z", false, doc_.canUndo())) a.action = "undo";
    if (ImGui::MenuItem("Redo", "Ctrl+Y", false, doc_.canRedo())) a.action = "redo";
    ImGui::Separator();
    // Sketch reuse: the selected part copied, a copy pasted at the canvas's centre (Ctrl+V:
    // under the pointer), then dragged where it goes with its handle.
    if (ImGui::MenuItem("Copy part", "Ctrl+C", false, tree_.selected() != blobtree::kNoNode))
      a.action = "copy", a.node = tree_.selected();
    if (ImGui::MenuItem("Paste part", "Ctrl+V", false, clipboard_.has_value()))
      a.action = "paste", a.a = canvasArea().center().x, a.b = canvasArea().center().y;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    if (ImGui::MenuItem("Front", "1")) a.action = "view", a.text = "front";
    if (ImGui::MenuItem("Side", "3")) a.action = "view", a.text = "side";
    if (ImGui::MenuItem("Top", "7")) a.action = "view", a.text = "top";
    if (ImGui::MenuItem("Fit the model", "F")) a.action = "view", a.text = "fit";
    ImGui::Separator();
    if (ImGui::MenuItem("Pen-and-ink preview", "I", inkMode_)) a.action = "shading", a.text = inkMode_ ? "shaded" : "ink";
    if (ImGui::MenuItem("Exact render", "E", exactMode_)) a.action = "shading", a.text = exactMode_ ? "shaded" : "exact";
    ImGui::Separator();
    if (ImGui::MenuItem("Symmetric strokes (mirror in x = 0)", "M", symmetric_))
      a.action = "symmetry", a.text = symmetric_ ? "off" : "on";
    if (ImGui::BeginMenu("Surface brush")) {
      // What an open stroke over the model lays along the surface.
      for (const char* b : {"tube", "groove", "beads", "ribbon"})
        if (ImGui::MenuItem(b, nullptr, sketch::brushName(brush_) == b)) a.action = "brush", a.text = b;
      ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Drawing board")) {
      // Open strokes drawn while a board is up are 3D strokes on it (patch strokes).
      if (ImGui::MenuItem("Facing the view", "B")) a.action = "board", a.text = "view";
      if (ImGui::MenuItem("Front (along z)")) a.action = "board", a.text = "front";
      if (ImGui::MenuItem("Side (along x)")) a.action = "board", a.text = "side";
      if (ImGui::MenuItem("Top (along y)")) a.action = "board", a.text = "top";
      if (ImGui::MenuItem("Off", nullptr, false, board_.has_value())) a.action = "board", a.text = "off";
      ImGui::EndMenu();
    }
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
  if (!a.action.empty()) perform(a);
}

void Modeler::saveCommand(bool saveAs) {
  // 1. A scene file: Save writes it again.
  if (!saveAs && !doc_.path().empty()) {
    UiAction a;
    a.action = "save", a.text = doc_.path();
    return perform(a);
  }
  // 2. Otherwise the dialog, on the scene's path, or a .json beside the script it came
  //    from (a script is never overwritten: Save writes the scene it made as JSON).
  fileDialog_ = true, fileDialogSave_ = true, fileDialogExport_.clear();
  if (!doc_.path().empty()) {
    fileDialogPath_ = doc_.path();
  } else if (!doc_.script().empty()) {
    fileDialogPath_ = std::filesystem::path(doc_.script()).replace_extension(".json").string();
    setStatus(doc_.script() + " is a Python script: Save writes the scene it made as a .json scene file (the script is not changed).");
  } else {
    fileDialogPath_ = "scene.json";
  }
}

void Modeler::drawFileDialog() {
  // A path field is the whole file dialog: type a path, then Open/Save (or Enter).
  if (!fileDialog_) return;
  ImGui::SetNextWindowPos(ImVec2(float(window_.width()) * 0.5f, float(window_.height()) * 0.35f), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(480, 0));
  bool open = true;
  const bool exporting = !fileDialogExport_.empty();
  const char* title = exporting ? "Export" : fileDialogSave_ ? "Save scene" : "Open scene";
  if (ImGui::Begin(title, &open, ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings)) {
    ImGui::TextUnformatted(fileDialogExport_ == "export-mesh"    ? "Mesh file (.obj, .ply, .stl, .glb):"
                           : fileDialogExport_ == "export-image" || fileDialogExport_ == "export-image-transparent"
                               ? "Image file (.png):"
                           : fileDialogExport_ == "export-ink"   ? "Drawing file (.svg, .png):"
                                                                 : "Scene file (.json):");
    ImGui::SetNextItemWidth(-1);
    if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
    const bool enter = ImGui::InputText("##path", &fileDialogPath_, ImGuiInputTextFlags_EnterReturnsTrue);
    const bool ok = ImGui::Button(exporting ? "Export" : fileDialogSave_ ? "Save" : "Open", ImVec2(120, 36)) || enter;
    ImGui::SameLine();
    if (ImGui::Button("Cancel", ImVec2(120, 36))) open = false;
    if (ok && !fileDialogPath_.empty()) {
      UiAction a;
      a.action = exporting ? fileDialogExport_ : fileDialogSave_ ? "save" : "open", a.text = fileDialogPath_;
      perform(a);
      if (!statusError_) open = false;
    }
  }
  ImGui::End();
  if (!open) fileDialog_ = false, fileDialogExport_.clear();
}

void Modeler::drawRecoveryPrompt() {
  // The orphaned recovery files one after another, newest first.
  if (!recoveryPrompt_) return;
  if (recovery_.orphans().empty()) {
    recoveryPrompt_ = false;
    return;
  }
  if (!ImGui::IsPopupOpen("Recover unsaved work?")) ImGui::OpenPopup("Recover unsaved work?");
  ImGui::SetNextWindowPos(ImVec2(float(window_.width()) * 0.5f, float(window_.height()) * 0.4f), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal("Recover unsaved work?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    const Recovery::Orphan o = recovery_.orphans().front();
    const std::size_t n = recovery_.orphans().size();
    ImGui::Text("An earlier session did not exit cleanly%s.\nIts unsaved work was autosaved at %s to\n  %s",
                n > 1 ? (" (" + std::to_string(n) + " recovery files, the newest first)").c_str() : "", o.when.c_str(),
                o.path.c_str());
    bool close = false;
    if (ImGui::Button("Recover it", ImVec2(160, 44))) {
      if (recoverOrphan(0)) {
        // The document holds one scene: the other files stay for a later start.
        const std::size_t rest = recovery_.orphans().size();
        while (!recovery_.orphans().empty() && !recovery_.keepForLater(0).empty()) {
        }
        if (rest) setStatus(status_ + " " + std::to_string(rest) + " more recovery file" + (rest == 1 ? " is" : "s are") + " offered at the next start.");
      }
    }
    ImGui::SameLine();
    if (ImGui::Button("Discard it", ImVec2(160, 44))) {
      recovery_.discard(0);
      setStatus("Discarded " + o.path + ".");
    }
    ImGui::SameLine();
    if (ImGui::Button("Later", ImVec2(120, 44))) {
      const std::string kept = recovery_.keepForLater(0);
      setStatus(kept.empty() ? "Could not move " + o.path + " aside." : "Kept " + kept + " for a later start.");
    }
    close = recovery_.orphans().empty();
    if (close) {
      recoveryPrompt_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

void Modeler::drawStatusBar() {
  const float w = float(window_.width()), h = float(window_.height());
  ImGui::SetNextWindowPos(ImVec2(0, h - float(statusHeight_)));
  ImGui::SetNextWindowSize(ImVec2(w, float(statusHeight_)));
  ImGui::SetNextWindowBgAlpha(0.92f);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                                 ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus;
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 6));
  if (ImGui::Begin("##status", nullptr, flags)) {
    if (statusError_) ImGui::TextColored(ImVec4(0.75f, 0.1f, 0.05f, 1), "%s", status_.c_str());
    else ImGui::TextUnformatted(status_.c_str());
    char right[128];
    if (!worker_.idle() || shownGeneration_ != requestedGeneration_)
      std::snprintf(right, sizeof right, "meshing...");
    else if (inkMode_ && !ink_.strokesFor(inkKey()))
      std::snprintf(right, sizeof right, "drawing in ink...");
    else if (inkMode_)
      std::snprintf(right, sizeof right, "%zu ink strokes, drawn in %.0f ms", ink_.strokeCount(), ink_.milliseconds());
    else if (exactMode_ && !exact_.settledFor(inkKey()))
      std::snprintf(right, sizeof right, "exact render...");
    else if (exactMode_)
      std::snprintf(right, sizeof right, "exact render in %.0f ms", exact_.milliseconds());
    else
      std::snprintf(right, sizeof right, "%zu triangles, %s %.0f ms", triangles_, meshIncremental_ ? "updated in" : "meshed in", meshMs_);
    const float tw = ImGui::CalcTextSize(right).x;
    ImGui::SameLine(std::max(ImGui::GetCursorPosX() + 20, w - tw - 12));
    ImGui::TextDisabled("%s", right);
  }
  ImGui::End();
  ImGui::PopStyleVar();
}

void Modeler::drawOverlay() {
  // On the canvas, under the panels: the navigation column, the stroke being drawn (or the
  // one waiting for the menu), and the crossing menu.
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  drawBoard(dl);
  nav_.draw(dl, pointer_, doc_.canUndo(), doc_.canRedo());
  auto polyline = [&](const std::vector<sketch::StrokeSample>& s, ImU32 col, float width) {
    if (s.size() < 2) return;
    std::vector<ImVec2> pts;
    pts.reserve(s.size());
    for (const auto& q : s) pts.emplace_back(float(q.x), float(q.y));
    dl->AddPolyline(pts.data(), int(pts.size()), col, 0, width);
  };
  if (owner_ == Owner::Canvas) polyline(gesture_, IM_COL32(30, 35, 60, 230), 3.f);
  if (!pending_.empty()) polyline(pending_, IM_COL32(30, 35, 60, 200), 3.f);
  if (owner_ == Owner::Menu) polyline(gesture_, IM_COL32(220, 110, 40, 200), 3.f);
  drawDetail(dl);
  drawBoundarySelection(dl);
  if (!menu_.isOpen() && owner_ != Owner::Canvas) drawHandle(dl);
  menu_.draw(dl, window_.largeFont(), pointer_);
}

}  // namespace blot::app::gui
