// The modeler's fallback without a display: the scene's mesh (PLY), a ray-traced image
// (PNG, render::renderScene) and a pen-and-ink drawing (SVG, npr::drawInk) in a folder.
#pragma once

#include <string>

namespace blot::app::gui {

// Writes NAME.ply, NAME.png and NAME_ink.svg for `scenePath` into `dir` (created if needed)
// and prints where on stdout; `why` says why there is no window; a .py script may run for
// `scriptTimeout` seconds (0: no limit). Returns the exit status.
int writeHeadless(const std::string& scenePath, const std::string& dir, const std::string& why, int resolution,
                  double scriptTimeout = 0);

// Why no window can be opened here ("" when $DISPLAY or $WAYLAND_DISPLAY is set).
std::string noDisplayReason();

}  // namespace blot::app::gui
