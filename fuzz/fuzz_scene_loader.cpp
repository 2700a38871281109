// libFuzzer target for the scene loader: any byte string must either load into a tree that
// satisfies the invariants, saves and reloads to the same scene, or fail with blot::Error;
// the loaded scene's pen-and-ink style must read or fail with blot::Error.
// Nothing else (a crash, a hang, another exception) is acceptable.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "blot/blobtree/error.h"
#include "blot/blobtree/eval_reference.h"
#include "blot/blobtree/scene.h"
#include "blot/npr/ink.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace blot::blobtree;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  Scene s;
  try {
    s = parseScene(text, "fuzz.json");
  } catch (const blot::Error&) {
    return 0;
  }
  s.tree.checkInvariants();
  Scene again = parseScene(writeScene(s), "roundtrip.json");
  if (!(again == s)) std::abort();
  try {
    blot::npr::InkOptions o;
    blot::npr::applyStyle(s.style, o, "fuzz.json");
    if (!(o.style.width > 0 && o.style.taper >= 0 && o.style.taper <= 0.5 && o.style.widthMin <= o.style.widthMax))
      std::abort();
  } catch (const blot::Error&) {
  }
  // The field must be finite and in [0, 1] at the centre of the bounds.
  if (!s.tree.empty()) {
    Box3 b = s.tree.worldBounds();
    if (!b.isEmpty()) {
      double v = ReferenceEvaluator(s.tree).value(b.center());
      if (!(v >= 0 && v <= 1)) std::abort();
    }
  }
  return 0;
}
