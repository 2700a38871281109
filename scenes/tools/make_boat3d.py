#!/usr/bin/env python3
"""Writes scenes/strokes3d/boat.json: 3D strokes of a sailing dinghy as a VR drawing tool
would record them (a little hand jitter), for `blot strokes3d --fit patches`: the hull drawn
as stations across it, a keel line and two chines (one group, one surface patch), a mast (a
single stroke, which stays a tube), and a sail drawn as battens and a leech beside the mast
(a second patch)."""
import json
import math
import random

random.seed(5)

L, B, D = 4.0, 1.5, 0.55  # hull length (x), beam (y), depth (z)


def jitter(p, s=0.004):
    return [round(c + random.uniform(-s, s), 4) for c in p]


def curve(f, n):
    """n points of f(t), t in [0, 1], drawn with f's z up and written with y up (Blot's)."""
    return [jitter(upright(f(i / (n - 1)))) for i in range(n)]


def upright(p):
    x, y, z = p
    return [x, z, -y]


def hull(x, y):
    """The hull's bottom: deepest on the keel amidships, rising to the gunwale (|y| = half
    beam there) and towards the bow and the stern; the beam narrows towards the bow."""
    s = x / (L / 2)  # -1 stern .. 1 bow
    half = 0.5 * B * (1 - 0.55 * max(s, 0) ** 2 - 0.12 * min(s, 0) ** 2)
    w = min(abs(y) / half, 1.0)
    return -D * (1 - w ** 2) * (1 - 0.45 * s ** 2) + 0.18 * max(s, 0) ** 2


def half_beam(x):
    s = x / (L / 2)
    return 0.5 * B * (1 - 0.55 * max(s, 0) ** 2 - 0.12 * min(s, 0) ** 2)


strokes = []
wood = [0.55, 0.35, 0.2]
# The keel line, bow to stern, first: each station crosses it and joins its group.
for frac, name in ((0.0, "keel"),):
    strokes.append({"name": name, "color": wood,
                    "points": curve(lambda t, f=frac: [-1.8 + 3.6 * t, f * half_beam(-1.8 + 3.6 * t), hull(-1.8 + 3.6 * t, f * half_beam(-1.8 + 3.6 * t))], 60)})
# Stations: across the hull from gunwale to gunwale.
for x in (-1.7, -1.1, -0.5, 0.1, 0.7, 1.3, 1.75):
    strokes.append({"name": f"station {x:+.1f}", "color": wood,
                    "points": curve(lambda t, x=x: [x, (2 * t - 1) * 0.97 * half_beam(x), hull(x, (2 * t - 1) * 0.97 * half_beam(x))], 40)})
# Two chines along the stations, on the hull's surface.
for frac, name in ((0.6, "chine port"), (-0.6, "chine starboard")):
    strokes.append({"name": name, "color": wood,
                    "points": curve(lambda t, f=frac: [-1.8 + 3.6 * t, f * half_beam(-1.8 + 3.6 * t), hull(-1.8 + 3.6 * t, f * half_beam(-1.8 + 3.6 * t))], 60)})
# The mast: one stroke straight up from the keel, a tube.
strokes.append({"name": "mast", "radius": 0.045, "color": [0.85, 0.8, 0.7],
                "points": curve(lambda t: [0.6, 0.0, -0.35 + 3.2 * t], 40)})
# The sail, abaft the mast with a gap, with a little belly.
sail = [0.95, 0.93, 0.85]


def sail_point(h, t):
    # h: height fraction (0 foot, 1 head); t: along the chord from luff to leech.
    z = 0.25 + 2.6 * h
    chord = 2.0 * (1 - h) + 0.15
    x = 0.48 - t * chord
    y = 0.18 * math.sin(math.pi * t) * (1 - 0.6 * h)
    return [x, y, z]


# A seam down the middle of the sail first, then battens across it from the top down (each
# crosses the seam, then lies in the patch's buffer zone), then the leech along their ends.
strokes.append({"name": "seam", "color": sail, "radius": 0.03,
                "points": curve(lambda t: sail_point(0.97 - 0.94 * t, 0.5), 40)})
for h in (0.85, 0.6, 0.35, 0.1):
    strokes.append({"name": f"batten {h:.2f}", "color": sail, "radius": 0.03,
                    "points": curve(lambda t, h=h: sail_point(h, 0.1 + 0.88 * t), 40)})
strokes.append({"name": "leech", "color": sail, "radius": 0.03,
                "points": curve(lambda t: sail_point(0.97 - 0.92 * t, 0.97), 40)})

doc = {"format": "blot-strokes3d", "version": 1, "radius": 0.04, "buffer": 0.12, "strokes": strokes}
with open("scenes/strokes3d/boat.json", "w") as f:
    json.dump(doc, f, indent=1)
print(f"scenes/strokes3d/boat.json: {len(strokes)} strokes")
