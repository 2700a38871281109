#!/usr/bin/env python3
"""Writes scenes/strokes3d/flower.json: 3D strokes as a VR drawing tool would record them
(a little hand jitter, uneven spacing): a stem, two leaves and five petals, which touch and
form one group, and a bee in the air beside it, a second group."""
import json
import math
import random

random.seed(3)


def jitter(p, s=0.006):
    return [round(c + random.uniform(-s, s), 4) for c in p]


def curve(f, n):
    return [jitter(f(i / (n - 1))) for i in range(n)]


strokes = []
# The stem: a gentle S from the ground up to the flower's centre at (0, 2, 0).
strokes.append({"name": "stem", "radius": 0.05, "color": [0.25, 0.55, 0.2],
                "points": curve(lambda t: [0.12 * math.sin(3 * t), 2 * t, 0.08 * math.sin(2 * t)], 40)})
# Two leaves: loops starting on the stem.
for side, h in ((1, 0.6), (-1, 1.0)):
    strokes.append({"name": f"leaf {'right' if side > 0 else 'left'}", "radius": 0.035, "color": [0.3, 0.6, 0.22],
                    "points": curve(lambda t, s=side, h=h: [s * 0.5 * math.sin(math.pi * t) ** 0.8 + s * 0.5 * t * 0.0 + 0.12 * math.sin(3 * h / 2),
                                                            h + 0.35 * t + 0.15 * math.sin(2 * math.pi * t),
                                                            0.12 * math.sin(math.pi * t)], 30)})
# Five petals: loops out from the centre and back.
for k in range(5):
    a = 2 * math.pi * k / 5
    strokes.append({"name": f"petal {k + 1}", "radius": 0.04, "color": [0.9, 0.75, 0.2],
                    "points": curve(lambda t, a=a: [0.12 * math.sin(3) + 0.55 * math.sin(math.pi * t) * math.cos(a + 0.5 * math.sin(2 * math.pi * t)),
                                                    2 + 0.55 * math.sin(math.pi * t) * math.sin(a + 0.5 * math.sin(2 * math.pi * t)),
                                                    0.08 * math.sin(2) + 0.1 * math.sin(math.pi * t)], 36)})
# A bee in the air: a body loop and two wings, a separate group.
c = [1.6, 2.6, 0.3]
strokes.append({"name": "bee body", "radius": 0.06, "color": [0.2, 0.15, 0.05],
                "points": curve(lambda t: [c[0] + 0.18 * math.cos(2 * math.pi * t), c[1] + 0.08 * math.sin(2 * math.pi * t), c[2]], 24)})
for s in (1, -1):
    strokes.append({"name": "bee wing", "radius": 0.02, "color": [0.8, 0.85, 0.9],
                    "points": curve(lambda t, s=s: [c[0] + 0.12 * math.sin(math.pi * t), c[1] + 0.05 + 0.2 * math.sin(math.pi * t) ** 2, c[2] + s * 0.12 * math.sin(math.pi * t)], 16)})

doc = {"format": "blot-strokes3d", "version": 1, "radius": 0.04, "strokes": strokes}
with open("scenes/strokes3d/flower.json", "w") as f:
    json.dump(doc, f, indent=1)
print(f"scenes/strokes3d/flower.json: {len(strokes)} strokes")
