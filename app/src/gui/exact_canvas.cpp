// The progressive exact render on the canvas: renders are made off the UI thread
// (exact_preview.h) and shown as one texture over the whole canvas, under the panels.
#include <imgui.h>

#include <cstdint>
#include <cstdio>
#include <vector>

#include "gl.h"
#include "modeler.h"

namespace blot::app::gui {

void Modeler::updateExact() {
  if (std::string err = exact_.poll(); !err.empty()) report("exact render: " + err);
  if (exactMode_ && exact_.settledFor(inkKey()) && exactAnnounced_ != inkKey()) {
    exactAnnounced_ = inkKey();
    // Batch runs say when the full render is shown (the tests wait for this line).
    if (opt_.batch())
      std::printf("blot: exact render %dx%d shown (%.0f ms)\n", window_.width(), window_.height(), exact_.milliseconds()),
          std::fflush(stdout);
  }
  // A stale render stops at once; the next starts once the mesh is current (the two would
  // compete for the cores, and a drag would start and cancel a render every frame).
  exact_.cancelUnless(exactMode_ ? std::optional(inkKey()) : std::nullopt);
  if (exactMode_ && worker_.idle() && shownGeneration_ == requestedGeneration_) exact_.update(doc_.scene(), inkKey());
}

bool Modeler::drawExactCanvas() {
  if (!exactMode_) return false;
  const render::Image* img = exact_.imageFor(inkKey());
  if (!img) return false;  // none for this model and view yet: the shaded mesh meanwhile
  // 1. The image into a texture when it is new (sRGB bytes, as writePng encodes them).
  if (!exactTexture_) {
    glGenTextures(1, &exactTexture_);
    glBindTexture(GL_TEXTURE_2D, exactTexture_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  if (exact_.takeNew()) {
    std::vector<std::uint8_t> bytes(img->rgb.size());
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = render::encodeSrgb(img->rgb[i]);
    glBindTexture(GL_TEXTURE_2D, exactTexture_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, img->width, img->height, 0, GL_RGB, GL_UNSIGNED_BYTE, bytes.data());
    glBindTexture(GL_TEXTURE_2D, 0);
  }
  // 2. Drawn over the whole window (a coarse one magnified), the panels on top.
  glViewport(0, 0, window_.fbWidth(), window_.fbHeight());
  glClearColor(0.6f, 0.62f, 0.66f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  ImGui::GetBackgroundDrawList()->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(exactTexture_)),
                                           ImVec2(0, 0), ImVec2(float(window_.width()), float(window_.height())));
  return true;
}

}  // namespace blot::app::gui
