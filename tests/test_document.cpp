// The modeler's document (app/src/gui/document.h) without a window: what later strokes need
// survives a resized window.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "blot/sketch/stroke_file.h"
#include "document.h"

using namespace blot;

namespace {

sketch::SketchStroke ellipse(sketch::Action action, double cx, double cy, double rx, double ry) {
  sketch::SketchStroke s;
  s.action = action;
  for (int i = 0; i <= 153; ++i) {
    const double a = 2 * std::numbers::pi * i / 150;
    s.points.push_back({cx + rx * std::cos(a), cy + ry * std::sin(a), 8.0 * i});
  }
  return s;
}

}  // namespace

TEST(Document, AResizedWindowKeepsThePreviousPrimitiveForAContourStroke) {
  app::gui::Document doc;
  blobtree::Camera cam;
  cam.projection = blobtree::Camera::Projection::Orthographic;
  cam.height = 4;
  const auto ring = doc.sketch(ellipse(sketch::Action::Inflate, 500, 400, 240, 200), 0, 1000, 800, cam).primitive;
  // The window grows (the same camera: 1400 x 900 shows 4 units vertically around the centre):
  // a contour stroke at the ring's centre still adds a hole to it.
  const auto r = doc.sketch(ellipse(sketch::Action::Contour, 700, 450, 60, 50), 1, 1400, 900, cam);
  EXPECT_EQ(r.primitive, ring);
  EXPECT_EQ(doc.tree().node(ring).curve.size(), 2u);
  EXPECT_EQ(doc.lastPrimitive(), ring);
}
