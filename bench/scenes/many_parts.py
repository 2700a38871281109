# Scenes of many point primitives for timing the node builders and the evaluators at scale.
#
#   blot info bench/scenes/many_parts.py   builds the model with `n = n + part` in a loop
#   BLOT_PARTS=100000 BLOT_OP=union BLOT_BUILD=nary blot info bench/scenes/many_parts.py
#   /usr/bin/python3 bench/scenes/many_parts.py 25000 blend out.json   writes a scene file
#
# BLOT_PARTS: how many parts (default 10000). BLOT_OP: blend, union, intersection or
# difference (default blend). BLOT_BUILD: loop (a + b in a loop, the default) or nary (one
# n-ary constructor call). The centres are random in a cube (fixed seed) whose side grows
# with the cube root of the count, so each part overlaps a handful of neighbours at any size.
import json
import os
import random
import sys

OPS = {"blend": "+", "union": "|", "intersection": "&", "difference": "-"}


def centres(count, seed=1):
    rng = random.Random(seed)
    side = 2.0 * count ** (1.0 / 3.0)
    return [(rng.uniform(0, side), rng.uniform(0, side), rng.uniform(0, side)) for _ in range(count)]


def build(blot, count, op="blend", how="loop"):
    cs = centres(count)
    if how == "nary":
        return getattr(blot, op)([blot.point(c, 1.0) for c in cs])
    n = blot.point(cs[0], 1.0)
    for c in cs[1:]:
        p = blot.point(c, 1.0)
        n = {"blend": n + p, "union": n | p, "intersection": n & p, "difference": n - p}[op]
    return n


def document(count, op="blend"):
    kids = [{"type": "point", "center": list(c), "radius": 1.0} for c in centres(count)]
    return {"format": "blot-scene", "version": 1, "root": {"type": op, "children": kids}}


if __name__ == "__main__" and len(sys.argv) > 1:
    with open(sys.argv[3], "w") as f:
        json.dump(document(int(sys.argv[1]), sys.argv[2]), f)
else:
    import blot

    scene = build(blot, int(os.environ.get("BLOT_PARTS", "10000")), os.environ.get("BLOT_OP", "blend"),
                  os.environ.get("BLOT_BUILD", "loop"))
