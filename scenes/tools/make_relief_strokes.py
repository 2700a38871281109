#!/usr/bin/env python3
"""Writes the bundled relief stroke files in scenes/relief/: a leaf, a butterfly and a cat mask
after figures 7 (m), 5 and 7 (c) of seed 000 (RegionSketch). Each is what a person would draw
in a 1280x800 window looking at the origin: a boundary curve (with holes for the mask), detail
strokes (soft and hard bumps, feature lines) and, for the butterfly, a refine curve drawn from
below that lifts the wing tips. Hand jitter with a fixed seed, time stamps 8 ms apart.
Run from the repository root, then replay them with `blot sketch` (see scenes/relief/README.md):
    python3 scenes/tools/make_relief_strokes.py
"""
import json
import math
import os
import random
import sys

W, H = 1280, 800
FRONT = {"eye": [0, 0, 6], "target": [0, 0, 0], "up": [0, 1, 0], "projection": "perspective", "fov": 35}
# Looking up from below (the relief plane seen edge-on): screen x is world x, screen up world z.
BELOW = {"eye": [0, -6, 0], "target": [0, 0, 0], "up": [0, 0, 1], "projection": "perspective", "fov": 35}
# World units per pixel on the plane through the origin (fov 35 at distance 6, 800 px high).
PX = 2 * 6 * math.tan(math.radians(17.5)) / H
rng = random.Random(29)


def stroke(fn, n, closed, jitter=0.35):
    """fn(u), u in [0, 1] (a little past 1 for a closed stroke, as a hand overshoots)."""
    pts = []
    m = int(n * 1.03) if closed else n + 1
    for i in range(m):
        x, y = fn(i / n)
        pts.append([round(x + rng.uniform(-jitter, jitter), 2), round(y + rng.uniform(-jitter, jitter), 2), 8 * i])
    return pts


def ellipse(cx, cy, rx, ry, angle=0.0, n=90, clockwise=False):
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    sign = -1 if clockwise else 1

    def f(u):
        a = sign * 2 * math.pi * u
        x, y = rx * math.cos(a), ry * math.sin(a)
        return cx + c * x - s * y, cy + s * x + c * y
    return stroke(f, n, True)


def polar(cx, cy, r_of, n=220):
    return stroke(lambda u: (cx + r_of(2 * math.pi * u) * math.cos(2 * math.pi * u),
                             cy + r_of(2 * math.pi * u) * math.sin(2 * math.pi * u)), n, True)


def line(points, n=60):
    """An open stroke through window points (piecewise linear, evenly in parameter)."""
    k = len(points) - 1

    def f(u):
        t = min(u * k, k - 1e-9)
        i = int(t)
        w = t - i
        a, b = points[i], points[i + 1]
        return a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w
    return stroke(f, n, False, jitter=0.25)


def arc(cx, cy, r, a0, a1, n=40):
    return stroke(lambda u: (cx + r * math.cos(math.radians(a0 + (a1 - a0) * u)),
                             cy + r * math.sin(math.radians(a0 + (a1 - a0) * u))), n, False, jitter=0.25)


def leaf():
    # The outline: a pointed leaf 520 px long, fuller towards the stalk end.
    x0, x1, cy = 380, 900, 400

    def f(u):
        t = (u % 1.0) * 2
        if t < 1:  # upper edge, stalk (left) to tip (right)
            s = t
            return x0 + (x1 - x0) * s, cy - 150 * math.sin(math.pi * s) ** 0.85 * (1.1 - 0.35 * s)
        s = t - 1  # lower edge, tip back to the stalk
        return x1 - (x1 - x0) * s, cy + 150 * math.sin(math.pi * (1 - s)) ** 0.85 * (1.1 - 0.35 * (1 - s))
    strokes = [{"action": "relief-boundary", "name": "leaf", "laplacian": 1.2, "thickness": 0.04, "color": [0.45, 0.62, 0.3],
                "points": stroke(f, 260, True)}]
    # The midrib (a valley seen from above) and five pairs of side veins curving to the tip.
    strokes.append({"action": "feature-line", "p": -0.7, "gamma": 0.05,
                    "points": line([[400, 402], [560, 399], [720, 398], [880, 400]], 80)})
    for i, x in enumerate([460, 540, 620, 700, 780]):
        reach = 120 - 14 * i
        for side in (-1, 1):
            strokes.append({"action": "feature-line", "p": -0.35, "gamma": 0.03,
                            "points": line([[x, 400 + 4 * side], [x + 0.5 * reach, 400 + side * 0.55 * reach],
                                            [x + reach, 400 + side * 0.85 * reach]], 40)})
    # Two soft bumps: the blade bulges a little more between the veins near the stalk.
    strokes.append({"action": "soft-bump", "f": 2.5, "points": ellipse(500, 345, 40, 22, -15)})
    strokes.append({"action": "soft-bump", "f": 2.5, "points": ellipse(500, 455, 40, 22, 15)})
    return FRONT, strokes


def butterfly():
    # Four wings around a slim body: the radius dips at the horizontal and vertical; the
    # upper wings (window y < 400) are larger.
    def r_of(a):
        lobe = abs(math.sin(2 * a)) ** 0.55
        upper = 1.25 if math.sin(a) < 0 else 0.85
        return 230 * (0.16 + 0.84 * lobe) * upper
    strokes = [{"action": "relief-boundary", "name": "butterfly", "laplacian": 0.6, "thickness": 0.035,
                "color": [0.85, 0.55, 0.2], "points": polar(640, 400, r_of, 320)}]
    # Wing spots (hard bumps, raised with a crisp rim) and the body (a ridge).
    for (cx, cy, rx, ry, ang, q) in [(500, 270, 45, 30, -35, 3.0), (780, 270, 45, 30, 35, 3.0),
                                     (540, 510, 30, 22, 30, -2.5), (740, 510, 30, 22, -30, -2.5)]:
        strokes.append({"action": "hard-bump", "q": q, "band": 0.03, "points": ellipse(cx, cy, rx, ry, ang)})
    strokes.append({"action": "feature-line", "p": 1.2, "gamma": 0.04, "points": line([[640, 300], [640, 400], [640, 500]], 60)})
    # Wing veins, radiating from the body.
    for (dx, dy) in [(-1, -0.8), (1, -0.8), (-1, 0.7), (1, 0.7)]:
        strokes.append({"action": "feature-line", "p": -0.4, "gamma": 0.03,
                        "points": line([[640 + 20 * dx, 400 + 20 * dy], [640 + 120 * dx, 400 + 120 * dy]], 30)})
    # The refine curve, drawn from below: boundary heights h(u) = 0.5 |u|^1.6 (world units),
    # so the wing tips lift and the body stays on the plane.
    prof = []
    for i in range(61):
        u = -1.35 + 2.7 * i / 60
        h = 0.5 * abs(u) ** 1.6
        prof.append([640 + u / PX, 400 - h / PX])
    strokes.append({"action": "refine", "camera": BELOW, "points": line(prof, 120)})
    return FRONT, strokes


def cat_mask():
    # A face with two ears (the radius swells towards 60 and 120 degrees above the horizontal).
    def r_of(a):
        up = -math.sin(a)  # window y grows downwards
        # Angular distance to each ear's direction (up-right and up-left in window terms).
        ears = sum(math.exp(-((math.atan2(math.sin(a - c), math.cos(a - c))) / 0.16) ** 2)
                   for c in (-math.pi / 3.2, -math.pi + math.pi / 3.2))
        return 210 * (1 + 0.05 * up) + 95 * ears
    strokes = [{"action": "relief-boundary", "name": "cat mask", "laplacian": 1.6, "thickness": 0.04,
                "color": [0.92, 0.88, 0.8], "points": polar(640, 420, r_of, 320)}]
    # Two eye holes (the region has genus 2).
    strokes.append({"action": "relief-boundary", "points": ellipse(560, 380, 46, 24, 12, clockwise=True)})
    strokes.append({"action": "relief-boundary", "points": ellipse(720, 380, 46, 24, -12, clockwise=True)})
    # The nose (hard bump), the cheeks (soft bumps) and the ears' insides (dents).
    strokes.append({"action": "hard-bump", "q": 4.0, "band": 0.03,
                    "points": polar(640, 470, lambda a: 26 * (1 + 0.25 * math.sin(a)), 60)})
    strokes.append({"action": "soft-bump", "f": 4.0, "points": ellipse(560, 510, 60, 40)})
    strokes.append({"action": "soft-bump", "f": 4.0, "points": ellipse(720, 510, 60, 40)})
    strokes.append({"action": "soft-bump", "f": -3.0, "points": ellipse(505, 235, 30, 45, 28)})
    strokes.append({"action": "soft-bump", "f": -3.0, "points": ellipse(775, 235, 30, 45, -28)})
    # Brows (ridges), the mouth and whiskers (valleys).
    strokes.append({"action": "feature-line", "p": 0.6, "gamma": 0.04, "points": arc(560, 385, 70, 200, 320)})
    strokes.append({"action": "feature-line", "p": 0.6, "gamma": 0.04, "points": arc(720, 385, 70, 220, 340)})
    strokes.append({"action": "feature-line", "p": -0.6, "gamma": 0.03, "points": arc(612, 505, 28, 20, 160)})
    strokes.append({"action": "feature-line", "p": -0.6, "gamma": 0.03, "points": arc(668, 505, 28, 20, 160)})
    for side in (-1, 1):
        for dy in (-14, 10):
            strokes.append({"action": "feature-line", "p": -0.4, "gamma": 0.025,
                            "points": line([[640 + side * 95, 500 + dy], [640 + side * 190, 488 + 1.6 * dy]], 30)})
    return FRONT, strokes


# The views of the bundled scenes (set after `blot sketch`, which keeps the drawing view).
THREE_QUARTER = {"leaf": {"eye": [1.6, -2.6, 5.2], "target": [0, 0, 0], "up": [0, 1, 0], "projection": "perspective", "fov": 35},
                 "butterfly": {"eye": [0.4, -4.4, 4.2], "target": [0, 0.1, 0.2], "up": [0, 1, 0], "projection": "perspective", "fov": 35},
                 "cat_mask": {"eye": [2.0, -1.2, 5.4], "target": [0, 0, 0], "up": [0, 1, 0], "projection": "perspective", "fov": 35}}


def set_cameras():
    for name, camera in THREE_QUARTER.items():
        path = os.path.join("scenes", "relief", name + ".json")
        with open(path) as f:
            text = f.read()
        doc = json.loads(text)
        doc["camera"] = camera
        with open(path, "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")
        print(path, "camera set")


def main():
    if "--cameras" in sys.argv:
        set_cameras()
        return
    out = os.path.join("scenes", "relief")
    os.makedirs(out, exist_ok=True)
    for name, make in (("leaf", leaf), ("butterfly", butterfly), ("cat_mask", cat_mask)):
        camera, strokes = make()
        doc = {"format": "blot-strokes", "version": 1,
               "view": {"width": W, "height": H, "camera": camera}, "strokes": strokes}
        path = os.path.join(out, name + ".strokes.json")
        with open(path, "w") as f:
            f.write('{"format": "blot-strokes", "version": 1,\n "view": ' + json.dumps(doc["view"]) + ',\n "strokes": [\n')
            f.write(",\n".join("  " + json.dumps(s) for s in strokes))
            f.write("\n ]}\n")
        print(path, len(strokes), "strokes")


if __name__ == "__main__":
    main()
