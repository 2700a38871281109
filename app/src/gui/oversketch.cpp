// Oversketching in the modeler: an open stroke from and to the contour of the selected part
// (its handle shown) goes to the sketcher as an oversketch stroke (sketch/src/oversketch.cpp),
// which replaces that stretch of the contour; one undoable step.
#include "blot/view/view.h"
#include "modeler.h"

namespace blot::app::gui {

bool Modeler::oversketch(const std::vector<sketch::StrokeSample>& samples) {
  // Only a part whose handle is shown (chosen by a tap or in the panel) is oversketched.
  if (!handlePos() || samples.size() < 2) return false;
  if (!sketch::findOversketch(doc_.tree(), view::ViewRays(view()), samples, {tree_.selected()})) return false;
  pending_ = samples;
  fire(sketch::Action::Oversketch);
  return true;
}

}  // namespace blot::app::gui
