"""Patches from 3D strokes and stroke files in the blot Python module (docs/python.md): the
patch() constructor, fit_patch(), strokes3d() and sketch(), run by ctest like test_module.py."""
import math
import os
import unittest

import numpy as np

import blot

SRC = os.environ.get("BLOT_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def wavy_strokes():
    """Three strokes along x and three along y over z = 0.1 sin(x)."""
    along = [[[x / 10, y, 0.1 * math.sin(x / 10)] for x in range(-10, 11)] for y in (-0.5, 0, 0.5)]
    across = [[[x, y / 10, 0.1 * math.sin(x)] for y in range(-6, 7)] for x in (-0.8, 0, 0.8)]
    return along + across


class Patches(unittest.TestCase):
    def test_fit_patch_passes_through_the_strokes(self):
        strokes = wavy_strokes()
        p = blot.fit_patch(strokes, thickness=0.04, radius=0.1, buffer=0.1)
        self.assertEqual(p.type, "patch")
        self.assertEqual(len(p.params["control"]), p.params["rows"] * p.params["cols"])
        scene = blot.Scene(p)
        pts = np.array([q for s in strokes for q in s])
        # Every sample lies inside the shell (within 0.5 % of the size of the surface).
        self.assertGreater(scene.value(pts, exact=True).min(), 0.5)
        # Above the surface by more than the shell reaches, the field is 0.
        self.assertEqual(scene.value(pts + [0, 0, 0.5], exact=True).max(), 0.0)

    def test_fit_patch_refuses_strokes_without_a_surface(self):
        with self.assertRaisesRegex(ValueError, "single stroke"):
            blot.fit_patch(wavy_strokes()[:1])
        line = [[x / 10, 0, 0] for x in range(20)]
        with self.assertRaisesRegex(ValueError, "along a line"):
            blot.fit_patch([line, [[x, 0.01, 0] for x, _, _ in line]], buffer=0.05)
        with self.assertRaisesRegex(ValueError, r"\[x, y, z\]"):
            blot.fit_patch([[[0, 0]], [[1, 1]]])

    def test_patch_constructor_checks_like_the_loader(self):
        net = [[c, r, 0.2 * (c == 1 or c == 2) * (r == 1 or r == 2)] for r in range(4) for c in range(4)]
        p = blot.patch(net, 4, 4, [[[0.2, 0.2], [0.8, 0.2], [0.5, 0.8]]], radius=0.2)
        self.assertGreater(blot.Scene(p).value([[1.5, 1.4, 0.16]], exact=True)[0], 0.0)
        with self.assertRaisesRegex(ValueError, "rows x cols = 20"):
            blot.patch(net, 4, 5, [[[0.2, 0.2], [0.8, 0.2], [0.5, 0.8]]])

    def test_strokes3d_fits_the_boat(self):
        tubes = blot.strokes3d(os.path.join(SRC, "scenes/strokes3d/boat.json"))
        patches = blot.strokes3d(os.path.join(SRC, "scenes/strokes3d/boat.json"), fit="patches")
        kinds = [n["type"] for n in _nodes(patches)]
        self.assertEqual(kinds.count("patch"), 2, "the hull and the sail")
        self.assertEqual(kinds.count("polyline"), 1, "the mast stays a tube")
        self.assertEqual([n["type"] for n in _nodes(tubes)].count("patch"), 0)
        with self.assertRaisesRegex(ValueError, "fit must be"):
            blot.strokes3d(os.path.join(SRC, "scenes/strokes3d/boat.json"), fit="nurbs")


class SketchTest(unittest.TestCase):
    def test_sketch_plays_open_boundaries_and_align_curves(self):
        # The gecko's outline is two open strokes: one relief. The duck's wing is aligned to
        # its body: an align entry, its root edge moved.
        gecko = [n for n in _nodes(blot.sketch(os.path.join(SRC, "scenes/relief/gecko.strokes.json"))) if n["type"] == "relief"]
        self.assertEqual(len(gecko), 1)
        self.assertEqual(len(gecko[0]["hard_bumps"]), 6)
        duck = {n.get("name"): n for n in _nodes(blot.sketch(os.path.join(SRC, "scenes/relief/duck.strokes.json")))}
        self.assertEqual(len(duck["wing"]["align"]), 1)
        self.assertTrue(all(len(p) == 3 for p in duck["wing"]["align"][0]["points"]))
        self.assertNotIn("align", duck["duck"])
        with self.assertRaisesRegex(ValueError, "no-such.strokes.json"):
            blot.sketch(os.path.join(SRC, "no-such.strokes.json"))
        with self.assertRaisesRegex(ValueError, "grid must be"):
            blot.sketch(os.path.join(SRC, "scenes/relief/gecko.strokes.json"), grid=4)


def _nodes(scene):
    import json
    out, todo = [], [json.loads(scene.to_json())["root"]]
    while todo:
        n = todo.pop()
        out.append(n)
        todo.extend(n.get("children", []))
    return out


if __name__ == "__main__":
    unittest.main()
