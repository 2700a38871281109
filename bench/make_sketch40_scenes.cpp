// Writes the 40 spheres of bench_common.h twice, as inflated circles and as point primitives,
// so that `blot mesh` can be timed on both as whole processes (templates built included).
// Usage: make_sketch40_scenes SKETCHED.json POINTS.json
#include <cstdio>

#include "bench_common.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"

int main(int argc, char** argv) {
  using namespace blot::blobtree;
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_sketch40_scenes SKETCHED.json POINTS.json\n");
    return 2;
  }
  try {
    for (int i = 0; i < 2; ++i) {
      Scene s;
      s.tree = blot::bench::makeSpheres40(i == 0);
      saveScene(s, argv[1 + i]);
    }
  } catch (const blot::Error& e) {
    std::fprintf(stderr, "make_sketch40_scenes: %s\n", e.what());
    return 1;
  }
  return 0;
}
