#!/usr/bin/env python3
"""Writes the bundled stroke files in scenes/strokes/ (one per sketch action, and a dog like
figure 13 of the ShapeShop paper). The strokes are what a person would draw in a
1280x800 window: closed loops sampled every few pixels with a little hand jitter (fixed
seed), time stamps 8 ms apart. Run from the repository root:
    python3 scenes/tools/make_strokes.py
"""
import json
import math
import os
import random

W, H = 1280, 800
CAMERA = {"eye": [0, 0, 6], "target": [0, 0, 0], "up": [0, 1, 0],
          "projection": "perspective", "fov": 35}
rng = random.Random(13)


def loop(fn, n, jitter=0.4, overshoot=0.03):
    """A closed stroke: fn(u) for u in [0, 1 + overshoot) with jitter, as [x, y, t]."""
    pts = []
    for i in range(int(n * (1 + overshoot))):
        x, y = fn(i / n)
        pts.append([round(x + rng.uniform(-jitter, jitter), 2),
                    round(y + rng.uniform(-jitter, jitter), 2), 8 * i])
    return pts


def ellipse(cx, cy, rx, ry, n=120, angle=0.0):
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))

    def f(u):
        a = 2 * math.pi * u
        x, y = rx * math.cos(a), ry * math.sin(a)
        return cx + c * x - s * y, cy + s * x + c * y
    return loop(f, n)


def polygon(corners, n_per_side=30, rounding=0.0):
    """A closed polygon (window pixels), optionally with rounded corners."""
    k = len(corners)

    def f(u):
        t = (u % 1.0) * k
        i = int(t)
        a, b = corners[i % k], corners[(i + 1) % k]
        w = t - i
        return a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w
    return loop(f, n_per_side * k)


def star(cx, cy, r_out, r_in, points=5, n=200):
    def f(u):
        a = 2 * math.pi * u - math.pi / 2
        # Smooth star: the radius oscillates between r_in and r_out.
        r = r_in + (r_out - r_in) * (0.5 + 0.5 * math.cos(points * (a + math.pi / 2)))
        return cx + r * math.cos(a), cy + r * math.sin(a)
    return loop(f, n)


def write(name, strokes, camera=CAMERA):
    doc = {"format": "blot-strokes", "version": 1,
           "view": {"width": W, "height": H, "camera": camera}, "strokes": strokes}
    path = os.path.join("scenes", "strokes", name)
    with open(path, "w") as f:
        # One stroke per line keeps the files readable and diffable.
        f.write('{"format": "blot-strokes", "version": 1,\n')
        f.write(' "view": ' + json.dumps(doc["view"]) + ',\n "strokes": [\n')
        f.write(",\n".join("  " + json.dumps(s) for s in strokes))
        f.write("\n ]}\n")
    print(path)


def main():
    # inflate: a circle (nearly a sphere) and a thick-and-thin peanut beside it.
    write("inflate.json", [
        {"action": "inflate", "name": "ball", "points": ellipse(440, 400, 170, 170), "color": [0.85, 0.45, 0.3]},
        {"action": "inflate", "name": "peanut", "width": 0.8, "color": [0.4, 0.6, 0.85],
         "points": loop(lambda u: (900 + 150 * math.cos(2 * math.pi * u),
                                   400 + (60 + 45 * math.cos(4 * math.pi * u)) * math.sin(2 * math.pi * u)), 160)},
    ])
    # contour: an outer contour and a hole, inflated together (genus 1).
    write("inflate_hole.json", [
        {"action": "inflate", "name": "ring", "points": ellipse(640, 400, 260, 200), "color": [0.9, 0.75, 0.3]},
        {"action": "contour", "points": ellipse(640, 400, 110, 80)},
    ])
    # sweep: a star with round caps and a sharp-capped slab.
    write("sweep.json", [
        {"action": "sweep", "name": "star", "points": star(430, 400, 200, 110), "color": [0.9, 0.8, 0.2]},
        {"action": "sweep", "name": "slab", "caps": "sharp", "length": 0.6, "color": [0.5, 0.7, 0.5],
         "points": polygon([(800, 250), (1050, 250), (1050, 550), (800, 550)])},
    ])
    # revolve: a torus (a circle beside its axis) and a spinning top (a profile crossing it).
    write("revolve.json", [
        {"action": "revolve", "name": "torus", "axis": [[400, 100], [400, 700]], "color": [0.6, 0.4, 0.8],
         "points": ellipse(520, 400, 70, 70)},
        {"action": "revolve", "name": "top", "color": [0.3, 0.7, 0.7],
         "points": loop(lambda u: (950 + 120 * math.sin(2 * math.pi * u) * (1 + 0.6 * math.cos(2 * math.pi * u)) / 1.6,
                                   400 - 170 * math.cos(2 * math.pi * u)), 160)},
    ])
    # blend: a body with a head and an arm blended on.
    write("blend.json", [
        {"action": "inflate", "name": "body", "points": ellipse(640, 440, 150, 220), "color": [0.8, 0.5, 0.4]},
        {"action": "blend", "name": "head", "place": "middle", "points": ellipse(640, 190, 90, 85)},
        {"action": "blend", "name": "arm", "points": ellipse(800, 420, 140, 40, angle=-25)},
    ])
    # cut: a swept block with a hole through it and a notch across its silhouette.
    write("cut.json", [
        {"action": "sweep", "name": "block", "length": 1.2, "caps": "sharp", "color": [0.75, 0.75, 0.8],
         "points": polygon([(390, 220), (890, 220), (890, 580), (390, 580)])},
        {"action": "cut", "name": "hole", "points": ellipse(560, 400, 80, 80)},
        {"action": "cut", "name": "notch", "points": polygon([(800, 170), (960, 330), (960, 170)])},
    ])
    # The dog of the ShapeShop paper's figure 13, facing right: body, head, snout, ears and
    # tail blended on in the side view; legs at explicit depths either side of the body.
    brown, dark = [0.72, 0.52, 0.33], [0.35, 0.24, 0.16]
    strokes = [
        {"action": "inflate", "name": "body", "points": ellipse(600, 410, 240, 110), "color": brown},
        {"action": "blend", "name": "head", "place": "middle", "points": ellipse(840, 290, 80, 78), "color": brown},
        {"action": "blend", "name": "snout", "place": "middle", "points": ellipse(940, 315, 62, 36, angle=10), "color": brown},
        {"action": "blend", "name": "nose", "place": "middle", "points": ellipse(998, 318, 16, 14), "color": dark},
        {"action": "blend", "name": "ear", "depth": -0.2, "points": ellipse(805, 235, 22, 60, angle=-20), "color": dark},
        {"action": "blend", "name": "ear", "depth": 0.2, "points": ellipse(805, 235, 22, 60, angle=-20), "color": dark},
        {"action": "blend", "name": "tail", "place": "middle", "points": ellipse(345, 285, 95, 22, angle=50), "color": brown},
    ]
    for name, x, depth in [("front leg", 770, -0.28), ("front leg", 770, 0.28),
                           ("hind leg", 440, -0.28), ("hind leg", 440, 0.28)]:
        strokes.append({"action": "blend", "name": name, "depth": depth, "color": brown,
                        "points": ellipse(x, 540, 34, 120)})
    write("dog.json", strokes)
    # A centipede of 100 sketched parts (a model the size ShapeShop handled interactively):
    # 34 body segments along a wave, the first inflated and the others blended on, a leg
    # either side of each of the 32 middle segments, and two antennae.
    green, dark_green = [0.45, 0.62, 0.3], [0.25, 0.35, 0.18]
    strokes = []
    for k in range(34):
        x = 1080 - 26 * k
        y = 400 + 40 * math.sin(k / 34 * 2 * math.pi)
        r = 34 if k == 0 else 26 - 8 * (k / 33) ** 2
        stroke = {"action": "inflate" if k == 0 else "blend", "name": "head" if k == 0 else "segment",
                  "points": ellipse(x, y, r, r * 0.95, n=64), "color": dark_green if k == 0 else green}
        if k > 0:
            stroke["place"] = "middle"
        strokes.append(stroke)
    for k in range(1, 33):
        x = 1080 - 26 * k
        y = 400 + 40 * math.sin(k / 34 * 2 * math.pi)
        for depth, lean in ((-0.06, -18), (0.06, 18)):
            strokes.append({"action": "blend", "name": "leg", "depth": depth, "color": dark_green,
                            "points": ellipse(x + lean * 0.4, y + 34, 5, 30, n=48, angle=lean)})
    for depth in (-0.04, 0.04):
        strokes.append({"action": "blend", "name": "antenna", "depth": depth, "color": dark_green,
                        "points": ellipse(1092, 372, 6, 55, n=48, angle=-40)})
    write("centipede.json", strokes)
    # A fish with a dorsal fin drawn as 3D strokes (patch-stroke, seed 001), all seen from
    # the fish's side (+x): the body inflated, then three strokes on a drawing board in its
    # middle plane (x = 0) above its back: the front edge, the back edge and a line across
    # them. The first waits as a tube, the second makes a patch with it, the third
    # fits the patch again; the fin is blended onto the back.
    blue, fin_color = [0.35, 0.55, 0.8], [0.85, 0.55, 0.3]
    side = {"eye": [6, 0, 0], "target": [0, 0, 0], "up": [0, 1, 0], "projection": "perspective", "fov": 35}
    board = {"point": [0, 0, 0], "normal": [1, 0, 0]}

    def open_stroke(fn, n=60, jitter=0.3):
        return [[round(fn(i / n)[0] + rng.uniform(-jitter, jitter), 2),
                 round(fn(i / n)[1] + rng.uniform(-jitter, jitter), 2), 8 * i] for i in range(n + 1)]
    strokes = [{"action": "inflate", "name": "body", "camera": side, "color": blue, "points": ellipse(640, 400, 260, 105)},
               {"action": "patch-stroke", "name": "fin", "camera": side, "board": board, "color": fin_color,
                "points": open_stroke(lambda u: (560 + 60 * u, 312 - 150 * math.sin(0.5 * math.pi * u)))},
               {"action": "patch-stroke", "camera": side, "board": board,
                "points": open_stroke(lambda u: (620 + 90 * u, 162 + 150 * u * u))},
               {"action": "patch-stroke", "camera": side, "board": board,
                "points": open_stroke(lambda u: (570 + 130 * u, 255 + 10 * math.sin(math.pi * u)))}]
    write("fish_fin.json", strokes)


if __name__ == "__main__":
    main()
