"""Bad inputs through the Python module raise with a message that names what was wrong, as the
command line does (docs/python.md), and scene scripts keep the commands' stdout clean."""
import json
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np

import blot


class BadValues(unittest.TestCase):
    def test_field_values_at_nan_or_infinity_raise(self):
        scene = blot.Scene(blot.point(radius=2))
        for bad in (math.nan, math.inf, -math.inf):
            for exact in (False, True):
                with self.assertRaisesRegex(ValueError, r"points must be finite \(point 1 is not\)"):
                    scene.value(np.array([[0, 0, 0], [bad, 0, 0]]), exact=exact)
            with self.assertRaisesRegex(ValueError, "finite"):
                scene.gradient([0, bad, 0])

    def test_rotate_by_a_non_finite_angle_names_the_angle(self):
        for bad in (math.nan, math.inf):
            with self.assertRaisesRegex(ValueError, r"rotate: the angle must be a finite number of degrees \(got (nan|inf)\)"):
                blot.point().rotate([0, 0, 1], bad)

    def test_mesh_resolution_range_is_the_command_lines(self):
        scene = blot.Scene(blot.point(radius=2))
        for bad in (1, 4097):
            with self.assertRaisesRegex(blot.Error, r"between 2 and 4096 cells along the longest side \(got %d\)" % bad):
                scene.mesh(resolution=bad)
        self.assertGreater(len(scene.mesh(resolution=2)), 0)


class Scripts(unittest.TestCase):
    def test_print_in_a_script_goes_to_stderr(self):
        blot_exe = os.environ.get("BLOT")
        if not blot_exe:
            self.skipTest("BLOT (the blot executable) not set")
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "chatty.py")
            with open(path, "w") as f:
                f.write("import blot\nprint('building the scene')\nscene = blot.point(radius=1)\n")
            r = subprocess.run([blot_exe, "info", path, "--json"], capture_output=True, text=True, check=True)
            self.assertEqual(json.loads(r.stdout)["nodes"], 1)
            self.assertIn("building the scene", r.stderr)


if __name__ == "__main__":
    unittest.main()
