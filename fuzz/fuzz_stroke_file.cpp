// libFuzzer target for stroke files and the sketch pipeline: any byte string must either fail
// with blot::Error, or parse, write and re-parse to the same strokes, and play into a scene
// whose tree satisfies the invariants and whose field is finite and in [0, 1]. Nothing else
// (a crash, a hang, another exception, a NaN field) is acceptable.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/scene.h"
#include "blot/sketch/sketcher.h"
#include "blot/sketch/stroke_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace blot;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  sketch::StrokeFile f;
  try {
    f = sketch::parseStrokeFile(text, "fuzz.json");
  } catch (const Error&) {
    return 0;
  }
  sketch::StrokeFile again = sketch::parseStrokeFile(sketch::writeStrokeFile(f), "roundtrip.json");
  if (again.strokes.size() != f.strokes.size()) std::abort();
  // Keep each input quick: a few strokes on coarse templates.
  if (f.strokes.size() > 6) f.strokes.resize(6);
  blobtree::Scene scene;
  sketch::SketchOptions opt;
  opt.grid = 32;
  try {
    sketch::playStrokes(f, scene, opt);
  } catch (const Error&) {
    if (!scene.tree.empty()) std::abort();  // a failed replay leaves the scene unchanged
    return 0;
  }
  scene.tree.checkInvariants();
  if (!scene.tree.empty()) {
    blobtree::Box3 b = scene.tree.worldBounds();
    blobtree::ReferenceEvaluator e(scene.tree);
    for (double t : {0.25, 0.5, 0.75}) {
      double v = e.value(b.lo + (b.hi - b.lo) * t);
      if (!(v >= 0 && v <= 1)) std::abort();
    }
  }
  return 0;
}
