"""The blot Python module (docs/python.md), run by ctest with Debian's python3 and
PYTHONPATH=build/python; BLOT_SOURCE_DIR names the source tree."""
import json
import math
import os
import tempfile
import unittest

import numpy as np

import blot

SRC = os.environ.get("BLOT_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
ISO = 0.4542  # the Wyvill kernel's surface at 0.4542 R (approximately)


def euler_characteristic(mesh):
    tris = mesh.triangles.astype(np.int64)
    edges = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    unique_edges, counts = np.unique(edges, axis=0, return_counts=True)
    return len(mesh.vertices) - len(unique_edges) + len(tris), counts


class Nodes(unittest.TestCase):
    def test_primitives_take_positional_and_keyword_parameters(self):
        a = blot.point((1, 2, 3), 1.5, name="ball", color=(0.9, 0.1, 0.1))
        self.assertEqual(a.type, "point")
        self.assertEqual(a.name, "ball")
        self.assertEqual(a.params, {"type": "point", "center": [1, 2, 3], "radius": 1.5, "name": "ball",
                                    "color": [0.9, 0.1, 0.1]})
        s = blot.segment(np.array([0, -1, 0]), (0, 1, 0), radius=0.8, kernel="soft")
        self.assertEqual(s.params["a"], [0, -1, 0])
        self.assertEqual(s.params["kernel"], "soft")
        self.assertEqual(blot.ring(1.0, normal=(0, 1, 0)).params["ring_radius"], 1)
        self.assertEqual(blot.disc(0.5).params["disc_radius"], 0.5)

    def test_operators_flatten_same_kind_chains(self):
        a, b, c = blot.point((-1, 0, 0)), blot.point((0, 0, 0)), blot.point((1, 0, 0))
        self.assertEqual((a + b + c).type, "blend")
        self.assertEqual(len((a + b + c).children), 3)
        self.assertEqual(len((a | b | c).children), 3)
        self.assertEqual((a - b).type, "difference")
        self.assertEqual((a & b).type, "intersection")
        # A named operator is not flattened into.
        self.assertEqual(len((blot.blend(a, b, name="pair") + c).children), 2)
        self.assertEqual(len(blot.union([a, b], c).children), 3)

    def test_a_loop_of_additions_equals_one_n_ary_blend(self):
        # n = n + part in a loop builds the same node as blend(parts): the same document, the
        # same field; nodes made along the way keep their own children (values share, never
        # change), and a branch off an earlier node does not see later parts.
        rng = np.random.default_rng(5)
        parts = [blot.point(tuple(c), float(r)) for c, r in zip(rng.uniform(0, 12, (3000, 3)), rng.uniform(0.6, 1.4, 3000))]
        n = parts[0]
        seen = []
        for i, p in enumerate(parts[1:], start=2):
            n = n + p
            if i in (2, 40, 1000):
                seen.append((i, n))
        direct = blot.blend(parts)
        self.assertEqual(n, direct)
        self.assertEqual(n.to_json(), direct.to_json())
        self.assertEqual(json.loads(n.to_json())["children"], [json.loads(p.to_json()) for p in parts])
        for i, earlier in seen:
            self.assertEqual(len(earlier.children), i)
            self.assertEqual(earlier, blot.blend(parts[:i]))
        branch = seen[1][1] + parts[0]
        self.assertEqual(branch.children[-1], parts[0])
        self.assertEqual(len(branch.children), 41)
        self.assertEqual(len(seen[1][1].children), 40)
        self.assertEqual(n.children[1234], parts[1234])
        pts = np.concatenate([rng.uniform(-1, 13, (4000, 3)), rng.uniform(20, 30, (100, 3))])
        a, b = blot.Scene(n), blot.Scene(direct)
        self.assertEqual(a, b)
        np.testing.assert_array_equal(a.value(pts), b.value(pts))
        np.testing.assert_allclose(a.value(pts), b.value(pts, exact=True), atol=2e-5)
        self.assertEqual(a.value(pts[-100:]).max(), 0.0)
        # The same for the other chains, and names and placements keep the shared children.
        for op, make in ((lambda x, y: x | y, blot.union), (lambda x, y: x & y, blot.intersection),
                         (lambda x, y: x - y, blot.difference)):
            m = parts[0]
            for p in parts[1:50]:
                m = op(m, p)
            self.assertEqual(m, make(parts[:50]))
        moved = n.translate((1, 0, 0)).named("cloud")
        self.assertEqual(len(moved.children), 3000)
        self.assertEqual(moved.params["name"], "cloud")
        self.assertEqual(len((moved + parts[0]).children), 2)

    def test_checks_of_extended_chains_are_the_loaders(self):
        # Chains are checked without re-reading the subtree; the loader's rules still hold.
        deep = blot.point()
        for _ in range(255):
            deep = blot.transform(deep, translate=(0.1, 0, 0))
        with self.assertRaisesRegex(blot.Error, r"deeper than 256 levels"):
            blot.transform(deep)
        with self.assertRaisesRegex(blot.Error, r"deeper than 256 levels"):
            deep + blot.point()
        a = blot.point(id=7)
        with self.assertRaisesRegex(blot.Error, r"duplicate node id 7"):
            (a + blot.point()) + a
        with self.assertRaisesRegex(blot.Error, r"color"):
            (blot.point() + blot.point()).colored((2, 0, 0))
        with self.assertRaisesRegex(blot.Error, r"angle"):
            blot.bounded_blend(blot.point(), blot.point(), angle=90)

    def test_bad_parameters_raise_blot_errors(self):
        with self.assertRaisesRegex(blot.Error, r"radius = -1 is out of range"):
            blot.point(radius=-1)
        with self.assertRaisesRegex(blot.Error, r'missing the required key "b"'):
            blot.segment((0, 0, 0))
        with self.assertRaisesRegex(blot.Error, r"unknown key"):
            blot.point(colour=(1, 0, 0))
        with self.assertRaisesRegex(TypeError, r"at most 2 positional"):
            blot.point((0, 0, 0), 1, 2)
        with self.assertRaisesRegex(ValueError, r"finite"):
            blot.point((math.nan, 0, 0))
        with self.assertRaisesRegex(TypeError, r"children must be blot nodes"):
            blot.blend(blot.point(), 3)
        self.assertTrue(issubclass(blot.Error, ValueError))

    def test_transform_methods_compose_like_nested_transforms(self):
        # scale, rotate then translate on a node equals the same steps as transform nodes.
        base = blot.segment((0, 0, 0), (1, 0.3, 0), radius=0.7)
        chained = base.scale(1.5).rotate((0, 0, 1), 30).rotate((1, 0, 0), 45).translate((0.2, -0.4, 1))
        nested = blot.transform(blot.transform(blot.transform(blot.transform(base, scale=1.5), rotate=((0, 0, 1), 30)),
                                               rotate=((1, 0, 0), 45)), translate=(0.2, -0.4, 1))
        self.assertNotIn("children", chained.params)  # one node: its own transform key
        rng = np.random.default_rng(1)
        pts = rng.uniform(-2, 2, size=(500, 3))
        a, b = blot.Scene(chained).value(pts, exact=True), blot.Scene(nested).value(pts, exact=True)
        self.assertLess(np.max(np.abs(a - b)), 1e-9)
        # A non-uniform scale after a rotation needs a transform node, and still agrees.
        stretched = base.rotate((0, 0, 1), 30).scale((2, 1, 1))
        self.assertEqual(stretched.type, "transform")
        manual = blot.transform(blot.transform(base, rotate=((0, 0, 1), 30)), scale=(2, 1, 1))
        self.assertLess(np.max(np.abs(blot.Scene(stretched).value(pts, exact=True) -
                                      blot.Scene(manual).value(pts, exact=True))), 1e-9)


class Fields(unittest.TestCase):
    def test_sphere_values_and_gradients_on_arrays(self):
        scene = blot.Scene(blot.point(radius=2))
        r = ISO * 2
        dirs = np.random.default_rng(2).normal(size=(1000, 3))
        dirs /= np.linalg.norm(dirs, axis=1)[:, None]
        surface = scene.value(dirs * 0.9085, exact=True)  # 0.4542... * 2
        self.assertLess(np.max(np.abs(surface - 0.5)), 2e-3)
        values, grads = scene.evaluate(dirs * r)
        self.assertEqual(values.shape, (1000,))
        self.assertEqual(grads.shape, (1000, 3))
        # The gradient points inwards, along -p.
        cosines = np.sum(grads * -dirs, axis=1) / np.linalg.norm(grads, axis=1)
        self.assertGreater(np.min(cosines), 0.9999)
        # Float (compiled) and double (reference) agree within float tolerance.
        pts = np.random.default_rng(3).uniform(-1.2, 1.2, size=(2000, 3))
        self.assertLess(np.max(np.abs(scene.value(pts) - scene.value(pts, exact=True))), 1e-5)
        self.assertEqual(scene.value([0, 0, 0]).shape, (1,))
        with self.assertRaisesRegex(ValueError, r"shape \(N, 3\)"):
            scene.value(np.zeros((4, 2)))

    def test_the_gremlin_from_json_matches_blot_eval(self):
        # Python and the C++ command line give the same values on the same scene.
        import subprocess
        blot_exe = os.environ.get("BLOT")
        if not blot_exe:
            self.skipTest("BLOT (the blot executable) not set")
        path = os.path.join(SRC, "scenes", "gremlin.json")
        scene = blot.load(path)
        pts = np.random.default_rng(4).uniform(-1, 1, size=(8, 3)) * 1.5
        values = scene.value(pts, exact=True)
        for p, v in zip(pts, values):
            out = subprocess.run([blot_exe, "eval", path, *[repr(float(c)) for c in p], "--json", "--reference"],
                                 capture_output=True, text=True, check=True).stdout
            self.assertAlmostEqual(json.loads(out)["value"], v, places=9)


class Meshes(unittest.TestCase):
    def test_torus_mesh_arrays(self):
        mesh = blot.Scene(blot.ring(1.0, radius=0.8)).mesh(resolution=64)
        self.assertEqual(mesh.vertices.shape[1], 3)
        self.assertEqual(mesh.vertices.dtype, np.float32)
        self.assertEqual(mesh.triangles.dtype, np.uint32)
        self.assertEqual(mesh.normals.shape, mesh.vertices.shape)
        chi, counts = euler_characteristic(mesh)
        self.assertEqual(chi, 0, "a torus has genus 1")
        self.assertTrue(np.all(counts == 2), "watertight: every edge in two triangles")
        self.assertEqual(len(mesh), len(mesh.triangles))
        with tempfile.TemporaryDirectory() as d:
            mesh.save(os.path.join(d, "t.ply"))
            self.assertGreater(os.path.getsize(os.path.join(d, "t.ply")), 1000)


    def test_relief_with_two_holes_and_details(self):
        def circle(cx, cy, r, n=64, cw=False):
            sign = -1 if cw else 1
            return [[cx + r * math.cos(sign * 2 * math.pi * i / n), cy + r * math.sin(sign * 2 * math.pi * i / n)]
                    for i in range(n)]
        r = blot.relief([circle(0, 0, 1), circle(-0.45, 0, 0.25, cw=True), circle(0.45, 0, 0.25, cw=True)], 1.0,
                        thickness=0.15, radius=0.3,
                        hard_bumps=[{"curve": circle(0, 0.6, 0.2), "q": 3}],
                        feature_lines=[{"points": [[-0.6, -0.6], [0.6, -0.6]], "p": 0.5}])
        self.assertEqual(r.type, "relief")
        self.assertEqual(r.params["hard_bumps"][0]["q"], 3)
        scene = blot.Scene(r)
        # Between the holes and the crease the shell is raised (f > 0 bulges towards +z).
        zs = np.linspace(-0.3, 0.5, 81)
        v = scene.value(np.array([[0, -0.3, z] for z in zs]))
        self.assertGreater(v.max(), 0.5)
        self.assertGreater(zs[v.argmax()], 0.05)
        self.assertLess(v[-1], 0.5)
        self.assertLess(scene.value([[-0.45, 0, 0]])[0], 0.5, "a hole")
        chi, counts = euler_characteristic(scene.mesh(resolution=128))
        self.assertEqual(chi, -2, "a shell around a region with two holes has genus 2")
        self.assertTrue(np.all(counts == 2))
        with self.assertRaisesRegex(blot.Error, r'hard_bumps\[0\].*required key "q"'):
            blot.relief([circle(0, 0, 1)], hard_bumps=[{"curve": circle(0, 0, 0.3)}])


class Scenes(unittest.TestCase):
    def test_save_load_round_trip_with_camera_style_and_lights(self):
        root = blot.blend(blot.point((-0.5, 0, 0)), blot.point((0.5, 0, 0)), name="pair")
        cam = blot.Camera(eye=(0, 1, 5), fov=40)
        scene = blot.Scene(root, camera=cam, style={"particles": 500, "width_by": "tone"},
                           lights=[{"direction": [0, 1, 0]}])
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "s.json")
            scene.save(path)
            again = blot.load(path)
        self.assertEqual(again, scene)
        self.assertEqual(again.style["width_by"], "tone")
        self.assertEqual(again.camera.eye, [0, 1, 5])
        self.assertEqual(again.root.name, "pair")
        self.assertEqual(again.node_count, 3)
        self.assertEqual(blot.loads(scene.to_json()), scene)

    def test_bad_scenes_raise(self):
        with self.assertRaisesRegex(blot.Error, r"Scene: .*eye"):
            blot.Scene(blot.point(), camera={"eye": [0, 0, 0], "target": [0, 0, 0]})
        with self.assertRaisesRegex(blot.Error, r"no such file"):
            blot.load("/nonexistent/scene.json")
        with self.assertRaisesRegex(blot.Error, r"<string>:1:1"):
            blot.loads("[1, 2]")
        self.assertIsNone(blot.Scene().bounds)

    def test_render_and_ink_write_files(self):
        scene = blot.Scene(blot.point(radius=2))
        with tempfile.TemporaryDirectory() as d:
            png, svg = os.path.join(d, "a.png"), os.path.join(d, "a.svg")
            scene.render(png, width=64, height=48)
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
            strokes = scene.ink(svg, width=200, height=150, hatching=False, particles=500)
            self.assertEqual(strokes, 1, "one closed silhouette")
            with open(svg) as f:
                self.assertIn('class="silhouette"', f.read())
            with self.assertRaisesRegex(blot.Error, r"taper must be in"):
                scene.ink(svg, taper=3)
            with self.assertRaisesRegex(blot.Error, r"\.svg or \.png"):
                scene.ink(os.path.join(d, "a.pdf"))

    def test_render_transparent_and_flat_background(self):
        scene = blot.Scene(blot.point(radius=2))
        with tempfile.TemporaryDirectory() as d:
            clear, flat = os.path.join(d, "clear.png"), os.path.join(d, "flat.png")
            scene.render(clear, width=32, height=24, transparent=True)
            with open(clear, "rb") as f:
                head = f.read(26)
            self.assertEqual(head[25], 6, "RGBA (colour type 6)")
            scene.render(flat, width=32, height=24, background=(1, 1, 1))
            with open(flat, "rb") as f:
                self.assertEqual(f.read(26)[25], 2, "RGB (colour type 2)")
            with self.assertRaisesRegex(blot.Error, r"between 0 and 1"):
                scene.render(flat, background=(2, 0, 0))


if __name__ == "__main__":
    unittest.main()
