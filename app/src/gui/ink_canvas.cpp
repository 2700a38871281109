// The live pen-and-ink preview on the canvas: drawings are made off the UI thread
// (ink_preview.h) and drawn as ImGui polylines on white, under the panels.
#include <imgui.h>

#include <algorithm>

#include "gl.h"
#include "modeler.h"

namespace blot::app::gui {

InkPreview::Key Modeler::inkKey() const { return {doc_.revision(), camera_.camera(), window_.width(), window_.height()}; }

void Modeler::updateInk() {
  if (std::string err = ink_.poll(); !err.empty()) report("pen-and-ink preview: " + err);
  // A new drawing once the mesh is current (the two would compete for the cores).
  // The worker's mesh of this very tree, when it is the full one, serves the drawing's
  // visibility rays (no meshing again).
  if (inkMode_ && worker_.idle() && shownGeneration_ == requestedGeneration_)
    ink_.update(doc_.scene(), doc_.path().empty() ? "<scene>" : doc_.path(), inkKey(), opt_.resolution,
                shownMeshGeneration_ == requestedGeneration_ ? shownMesh_ : nullptr);
}

bool Modeler::drawInkCanvas() {
  if (!inkMode_) return false;
  const std::vector<npr::Stroke>* strokes = ink_.strokesFor(inkKey());
  if (!strokes) return false;  // out of date: the shaded mesh meanwhile
  // 1. White paper.
  glViewport(0, 0, window_.fbWidth(), window_.fbHeight());
  glClearColor(1.f, 1.f, 1.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // 2. The strokes in black: constant-width ones as polylines, varying ones segment by
  //    segment at the mean width of their ends.
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImU32 ink = IM_COL32(20, 20, 20, 255);
  std::vector<ImVec2> pts;
  for (const npr::Stroke& s : *strokes) {
    if (s.points.empty()) continue;
    if (s.points.size() == 1) {
      dl->AddCircleFilled(ImVec2(float(s.points[0].x), float(s.points[0].y)), float(std::max(0.5, 0.5 * s.widthAt(0))), ink, 8);
      continue;
    }
    if (s.widths.empty()) {
      pts.clear();
      for (const auto& p : s.points) pts.emplace_back(float(p.x), float(p.y));
      dl->AddPolyline(pts.data(), int(pts.size()), ink, s.closed ? ImDrawFlags_Closed : ImDrawFlags_None, float(s.width));
      continue;
    }
    for (std::size_t i = 0; i + 1 < s.points.size(); ++i)
      dl->AddLine(ImVec2(float(s.points[i].x), float(s.points[i].y)), ImVec2(float(s.points[i + 1].x), float(s.points[i + 1].y)),
                  ink, float(std::max(0.6, 0.5 * (s.widthAt(i) + s.widthAt(i + 1)))));
  }
  return true;
}

}  // namespace blot::app::gui
