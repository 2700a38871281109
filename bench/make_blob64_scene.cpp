// Writes scenes/blob64.json: the 64-blob benchmark shape of issue 2 (a blend of 64 point
// primitives of radius 0.5, centres from std::mt19937 seed 1 with
// uniform_real_distribution<double>(-1, 1), x, y, z per centre), so that `blot mesh` can be
// timed on it as a whole process. Usage: make_blob64_scene OUT.json
#include <cstdio>

#include "bench_common.h"
#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"

int main(int argc, char** argv) {
  using namespace blot::blobtree;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_blob64_scene OUT.json\n");
    return 2;
  }
  Scene s;
  s.tree = blot::bench::makeBlob64();
  try {
    saveScene(s, argv[1]);
  } catch (const blot::Error& e) {
    std::fprintf(stderr, "make_blob64_scene: %s\n", e.what());
    return 1;
  }
  return 0;
}
