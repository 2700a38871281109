// Stroke classification (ShapeShop's gestures, Schmidt, Wyvill, Sousa and Jorge, SBIM 2005,
// §4): a tap selects, a scribble erases (the sketcher's erase action), any
// other stroke is an open or closed stroke (stroke.h's filter decides which).
#pragma once

#include <vector>

#include "blot/sketch/stroke.h"

namespace blot::sketch {

// Tap: a press and release less than 6 px and 300 ms apart (a little more than a mouse's
// 5 px and 200 ms, for fingers).
bool isTap(const std::vector<StrokeSample>& s);

// Scribble: at least 4 reversals of more than 120 degrees and a path longer than 3 times the
// diagonal of the stroke's bounding box.
bool isScribble(const std::vector<StrokeSample>& s);
// The number of reversals the scribble test counts (for tests and the status line).
int countReversals(const std::vector<StrokeSample>& s);

}  // namespace blot::sketch
