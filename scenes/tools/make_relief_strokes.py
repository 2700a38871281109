#!/usr/bin/env python3
"""Writes the bundled relief stroke files in scenes/relief/: a leaf, a butterfly and a cat mask
after figures 7 (m), 5 and 7 (c) of RegionSketch (Liu, Hou, Hao & Qin), and the rest of its Table 1: a gecko
(fig. 10 b, its outline drawn in two open strokes), Baymax (fig. 7 e), a bag (fig. 7 k, genus 3)
and a lace butterfly (fig. 7 a, nineteen holes). Each is what a person would draw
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


def butterfly_radius(a):
    """The butterflies' outline in polar form: four wings, the radius dipping at the horizontal
    and the vertical; the upper wings (window y < 400) larger."""
    lobe = abs(math.sin(2 * a)) ** 0.55
    upper = 1.25 if math.sin(a) < 0 else 0.85
    return 230 * (0.16 + 0.84 * lobe) * upper


def smooth_union(a, b, k):
    """Polynomial smooth minimum of two signed distances (blend width k pixels)."""
    h = max(0.0, min(1.0, 0.5 + 0.5 * (b - a) / k))
    return b + (a - b) * h - k * h * (1 - h)


def capsule(px, py, ax, ay, bx, by, ra, rb):
    """Signed distance to a segment whose radius goes from ra at a to rb at b."""
    dx, dy = bx - ax, by - ay
    t = max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy)))
    return math.hypot(px - ax - t * dx, py - ay - t * dy) - (ra + (rb - ra) * t)


def ellipse_sd(px, py, cx, cy, rx, ry):
    """An ellipse's scaled signed distance (exact on the axes; enough for outlines)."""
    return (math.hypot((px - cx) / rx, (py - cy) / ry) - 1) * min(rx, ry)


def outline(sd, box, step=3.0, n=300):
    """The zero contour of sd(x, y) (< 0 inside) around the region's largest piece, traced by
    marching squares over `box` (x0, y0, x1, y1) and resampled to n points evenly by arc length:
    the window points a person's stroke around the shape would pass through."""
    x0, y0, x1, y1 = box
    nx, ny = int((x1 - x0) / step) + 1, int((y1 - y0) / step) + 1
    v = [[sd(x0 + i * step, y0 + j * step) for i in range(nx)] for j in range(ny)]

    def cross(a, b):  # the crossing on the grid edge between nodes a and b (j, i)
        fa, fb = v[a[0]][a[1]], v[b[0]][b[1]]
        t = fa / (fa - fb)
        return (x0 + (a[1] + t * (b[1] - a[1])) * step, y0 + (a[0] + t * (b[0] - a[0])) * step)
    links = {}

    def link(e1, e2):
        links.setdefault(e1, []).append(e2)
        links.setdefault(e2, []).append(e1)
    for j in range(ny - 1):
        for i in range(nx - 1):
            c = [(j, i), (j, i + 1), (j + 1, i + 1), (j + 1, i)]
            inside = [v[q[0]][q[1]] < 0 for q in c]
            edges = [tuple(sorted((c[k], c[(k + 1) % 4]))) for k in range(4) if inside[k] != inside[(k + 1) % 4]]
            if len(edges) == 2:
                link(edges[0], edges[1])
            elif len(edges) == 4:  # a saddle: the centre's sign decides which corners connect
                centre = sum(v[q[0]][q[1]] for q in c) / 4
                ks = [k for k in range(4) if inside[k] != inside[(k + 1) % 4]]
                e = [tuple(sorted((c[k], c[(k + 1) % 4]))) for k in ks]
                if (centre < 0) == inside[0]:
                    link(e[0], e[1]), link(e[2], e[3])
                else:
                    link(e[0], e[3]), link(e[1], e[2])
    loops, seen = [], set()
    for start in links:
        if start in seen:
            continue
        loop, prev, cur = [], None, start
        while cur not in seen:
            seen.add(cur)
            loop.append(cross(*cur))
            nxt = [e for e in links[cur] if e != prev and e not in seen]
            if not nxt:
                break
            prev, cur = cur, nxt[0]
        loops.append(loop)
    loop = max(loops, key=len)
    # Resample by arc length.
    arc = [0.0]
    for a, b in zip(loop, loop[1:] + loop[:1]):
        arc.append(arc[-1] + math.hypot(b[0] - a[0], b[1] - a[1]))
    pts, k = [], 0
    for m in range(n):
        target = arc[-1] * m / n
        while arc[k + 1] < target:
            k += 1
        a, b = loop[k], loop[(k + 1) % len(loop)]
        w = (target - arc[k]) / max(arc[k + 1] - arc[k], 1e-12)
        pts.append((a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w))
    return pts


def through(points, closed, overshoot=0.03, jitter=0.35):
    """A stroke through window points (a closed one runs a little past its start)."""
    n = len(points)
    m = n + int(overshoot * n) if closed else n
    return [[round(points[i % n][0] + rng.uniform(-jitter, jitter), 2),
             round(points[i % n][1] + rng.uniform(-jitter, jitter), 2), 8 * i] for i in range(m)]


def gecko():
    # Seen from above: head, body, four bent legs with round toe pads, a curling tail.
    def sd(x, y):
        d = ellipse_sd(x, y, 392, 400, 74, 50)
        d = smooth_union(d, capsule(x, y, 450, 400, 760, 405, 46, 40), 24)
        for (ax, ay, bx, by, cx, cy) in [(540, 395, 585, 300, 545, 240), (540, 410, 585, 500, 545, 560),
                                         (720, 395, 690, 305, 745, 250), (720, 410, 690, 500, 745, 555)]:
            leg = smooth_union(capsule(x, y, ax, ay, bx, by, 20, 15), capsule(x, y, bx, by, cx, cy, 15, 11), 10)
            d = smooth_union(d, leg, 14)
            d = smooth_union(d, math.hypot(x - cx, y - cy) - 20, 6)  # the toe pad
        tail = [(760, 405), (870, 430), (960, 400), (1000, 330), (960, 280)]
        for k in range(len(tail) - 1):
            (ax, ay), (bx, by) = tail[k], tail[k + 1]
            r = lambda u: 36 * (1 - 0.8 * u)
            d = smooth_union(d, capsule(x, y, ax, ay, bx, by, r(k / 4), r((k + 1) / 4)), 12)
        return d
    pts = outline(sd, (280, 180, 1060, 620), 3.0, 420)
    # The outline in two open strokes, split at the snout and the tail's tip, both drawn
    # from the snout (the second piece joins the first's start, the sketcher turns it round).
    snout = min(range(len(pts)), key=lambda i: pts[i][0])
    pts = pts[snout:] + pts[:snout]
    tip = min(range(len(pts)), key=lambda i: math.hypot(pts[i][0] - 960, pts[i][1] - 280))
    upper, lower = pts[:tip + 1], [pts[0]] + pts[tip:][::-1]
    strokes = [{"action": "relief-boundary", "name": "gecko", "laplacian": 1.4, "thickness": 0.04,
                "color": [0.45, 0.66, 0.42], "points": through(upper, False)},
               {"action": "relief-boundary", "name": "gecko", "laplacian": 1.4, "thickness": 0.04,
                "color": [0.45, 0.66, 0.42], "points": through(lower, False)}]
    # Eyes (hard bumps), the head and the body fuller (soft bumps), the spine (a ridge).
    for cy in (370, 430):
        strokes.append({"action": "hard-bump", "q": 4.0, "band": 0.03, "points": ellipse(370, cy, 20, 15)})
    strokes.append({"action": "soft-bump", "f": 2.2, "points": ellipse(400, 400, 46, 30)})
    strokes.append({"action": "soft-bump", "f": 2.2, "points": ellipse(620, 402, 120, 28)})
    strokes.append({"action": "feature-line", "p": 0.5, "gamma": 0.03, "points": line([[470, 401], [620, 403], [760, 405], [860, 428]], 60)})
    # The legs' creases at the elbows and knees (valleys) and the toe pads (raised, crisp).
    for (ax, ay, bx, by, cx, cy) in [(540, 395, 585, 300, 545, 240), (540, 410, 585, 500, 545, 560),
                                     (720, 395, 690, 305, 745, 250), (720, 410, 690, 500, 745, 555)]:
        strokes.append({"action": "feature-line", "p": -0.4, "gamma": 0.02, "points": line([[ax, ay + (by - ay) * 0.25], [bx, by], [cx + (bx - cx) * 0.35, cy + (by - cy) * 0.35]], 30)})
    for (cx, cy) in [(545, 240), (545, 560), (745, 250), (745, 555)]:
        strokes.append({"action": "hard-bump", "q": 2.5, "band": 0.03, "points": ellipse(cx, cy, 16, 16)})
    # The refine curve, drawn from below: the tail end lifts (boundary heights rising past
    # x = 0.9 world units).
    prof = []
    for i in range(61):
        u = -1.8 + 3.8 * i / 60
        h = 0.25 * max(0.0, u - 0.9) ** 1.5
        prof.append([640 + u / PX, 400 - h / PX])
    strokes.append({"action": "refine", "camera": BELOW, "points": line(prof, 120)})
    return FRONT, strokes


def baymax():
    # The silhouette: a small head on a big round body, short arms and legs.
    def sd(x, y):
        d = ellipse_sd(x, y, 640, 450, 170, 190)
        d = smooth_union(d, ellipse_sd(x, y, 640, 225, 70, 48), 30)
        for side in (-1, 1):
            d = smooth_union(d, capsule(x, y, 640 + side * 150, 350, 640 + side * 265, 500, 45, 40), 40)
            d = smooth_union(d, capsule(x, y, 640 + side * 75, 600, 640 + side * 80, 690, 50, 46), 20)
        return d
    strokes = [{"action": "relief-boundary", "name": "Baymax", "laplacian": 1.8, "thickness": 0.04,
                "color": [0.95, 0.95, 0.93], "points": through(outline(sd, (300, 120, 980, 780), 3.0, 360), True)}]
    # Fuller head, belly, arms and legs (soft bumps); the eyes sunk (negative f) and the chest
    # port (a slight dome).
    strokes.append({"action": "soft-bump", "f": 3.0, "points": ellipse(640, 225, 58, 38)})
    strokes.append({"action": "soft-bump", "f": 2.2, "points": ellipse(640, 470, 130, 150)})
    for side in (-1, 1):
        strokes.append({"action": "soft-bump", "f": 2.6, "points": ellipse(640 + side * 215, 430, 28, 70, -side * 38)})
        strokes.append({"action": "soft-bump", "f": 2.6, "points": ellipse(640 + side * 78, 650, 36, 40)})
        strokes.append({"action": "soft-bump", "f": -9.0, "points": ellipse(640 + side * 30, 222, 14, 14)})
    strokes.append({"action": "soft-bump", "f": 4.0, "points": ellipse(700, 330, 24, 24)})
    return FRONT, strokes


def bag():
    # A handbag: the body, a handle arch with its hole, and two buckle holes on the flap.
    def sd(x, y):
        body = capsule(x, y, 470, 470, 810, 470, 120, 120)
        body = max(body, y - 590)  # a flat bottom
        handle = abs(math.hypot(x - 640, y - 330) - 130) - 22
        handle = max(handle, y - 360)
        return smooth_union(body, handle, 18)
    strokes = [{"action": "relief-boundary", "name": "bag", "laplacian": 1.4, "thickness": 0.04,
                "color": [0.62, 0.38, 0.24], "points": through(outline(sd, (320, 160, 960, 620), 3.0, 380), True)}]
    # The handle's hole and two buckle slots (genus 3).
    strokes.append({"action": "relief-boundary", "points": ellipse(640, 300, 95, 60, clockwise=True)})
    strokes.append({"action": "relief-boundary", "points": ellipse(560, 460, 16, 8, clockwise=True)})
    strokes.append({"action": "relief-boundary", "points": ellipse(720, 460, 16, 8, clockwise=True)})
    # The flap and a front pocket (hard bumps, crisp rims), the body's fullness (soft bumps).
    # The flap: straight along the top, rounded below (drawn left to right, then back).
    flap = [(450 + 380 * i / 40, 372) for i in range(40)] + \
           [(830 - 380 * i / 60, 372 + 110 * math.sin(math.pi * i / 60)) for i in range(60)]
    strokes.append({"action": "hard-bump", "q": 2.0, "band": 0.025, "points": through(flap, True)})
    strokes.append({"action": "hard-bump", "q": 1.5, "band": 0.025, "points": ellipse(640, 540, 90, 30)})
    strokes.append({"action": "soft-bump", "f": 2.0, "points": ellipse(520, 500, 70, 60)})
    strokes.append({"action": "soft-bump", "f": 2.0, "points": ellipse(760, 500, 70, 60)})
    # Stitches along the flap's edge and the pocket's top, and the seams at the sides (valleys).
    strokes.append({"action": "feature-line", "p": -0.35, "gamma": 0.02, "points": arc(640, 372, 190, 20, 160, 60)})
    strokes.append({"action": "feature-line", "p": -0.35, "gamma": 0.02, "points": line([[560, 520], [720, 520]], 30)})
    strokes.append({"action": "feature-line", "p": -0.45, "gamma": 0.02, "points": line([[400, 420], [410, 560]], 30)})
    strokes.append({"action": "feature-line", "p": -0.45, "gamma": 0.02, "points": line([[880, 420], [870, 560]], 30)})
    return FRONT, strokes


def butterfly_lace():
    # The lace butterfly: the outline of the fig. 5 butterfly with nineteen cut-out holes, all
    # boundary strokes (one stroke type).
    r_of = butterfly_radius
    strokes = [{"action": "relief-boundary", "name": "lace butterfly", "laplacian": 0.8, "thickness": 0.05,
                "color": [0.3, 0.45, 0.8], "points": polar(640, 400, r_of, 320)}]
    holes = []
    for side in (-1, 1):
        # Upper wings: an arc of four holes and one in the middle; lower wings: three and one.
        for k in range(4):
            a = math.radians(-25 - 15 * k) if side > 0 else math.radians(-155 + 15 * k)
            r = 0.72 * r_of(a)
            holes.append((640 + r * math.cos(a), 400 + r * math.sin(a), 14, 9, math.degrees(a)))
        holes.append((640 + side * 110, 290, 22, 14, side * -40))
        for k in range(3):
            a = math.radians(30 + 15 * k) if side > 0 else math.radians(150 - 15 * k)
            r = 0.7 * r_of(a)
            holes.append((640 + r * math.cos(a), 400 + r * math.sin(a), 11, 7, math.degrees(a)))
        holes.append((640 + side * 75, 470, 14, 10, side * 30))
    holes.append((640, 520, 5, 14, 0))
    for (cx, cy, rx, ry, ang) in holes:
        strokes.append({"action": "relief-boundary", "points": ellipse(cx, cy, rx, ry, ang, 48, clockwise=True)})
    return FRONT, strokes


def duck():
    # Seed 000 Fig. 6: a duck's body drawn in the front view, then a wing drawn on a drawing
    # board in front of it (tilted: a gap opens between the wing's root and the body), its
    # root edge selected and an align curve drawn on the body beside it: the edge moves onto
    # the body and the wing bends to meet it, its feathers kept.
    def sd(x, y):
        d = ellipse_sd(x, y, 680, 460, 250, 140)
        d = smooth_union(d, math.hypot(x - 440, y - 270) - 85, 50)
        d = smooth_union(d, capsule(x, y, 380, 280, 300, 300, 30, 16), 12)  # the beak
        d = smooth_union(d, capsule(x, y, 880, 420, 965, 340, 50, 14), 30)  # the tail
        return d
    strokes = [{"action": "relief-boundary", "name": "duck", "laplacian": 2.2, "thickness": 0.05,
                "color": [0.95, 0.85, 0.35], "points": through(outline(sd, (200, 140, 1040, 640), 3.0, 360), True)},
               {"action": "hard-bump", "q": -3.0, "band": 0.03, "points": ellipse(430, 250, 14, 14)},
               {"action": "feature-line", "p": -0.4, "gamma": 0.03, "points": line([[300, 300], [380, 290]], 20)}]
    # The wing, on a board in front of the body, tilted about the vertical (its tip raised).
    board = {"point": [0.3, -0.05, 0.8], "normal": [-0.3, 0, 1]}
    strokes.append({"action": "relief-boundary", "name": "wing", "laplacian": 1.0, "thickness": 0.06,
                    "color": [0.92, 0.8, 0.3], "board": board, "points": ellipse(720, 440, 170, 62, -8, 160)})
    for k in range(3):
        strokes.append({"action": "feature-line", "p": -0.45, "gamma": 0.03,
                        "points": line([[620 + 40 * k, 445 - 8 * k], [760 + 30 * k, 440 - 16 * k], [860, 418]], 30)})
    # The root edge selected, then the align curve on the body just left of it.
    strokes.append({"action": "select-boundary", "points": ellipse(560, 455, 45, 80)})
    strokes.append({"action": "align", "points": line([[522, 408], [512, 440], [515, 475], [530, 502]], 40)})
    return FRONT, strokes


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
    r_of = butterfly_radius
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
                 "cat_mask": {"eye": [2.0, -1.2, 5.4], "target": [0, 0, 0], "up": [0, 1, 0], "projection": "perspective", "fov": 35},
                 "gecko": {"eye": [0.8, -3.4, 4.6], "target": [0.2, 0, 0.1], "up": [0, 1, 0], "projection": "perspective", "fov": 35},
                 "baymax": {"eye": [1.7, -1.4, 6.6], "target": [0, -0.1, 0], "up": [0, 1, 0], "projection": "perspective", "fov": 35},
                 "bag": {"eye": [1.8, -1.6, 5.4], "target": [0, 0, 0], "up": [0, 1, 0], "projection": "perspective", "fov": 35},
                 "duck": {"eye": [2.6, -2.2, 4.8], "target": [0.1, 0, 0.4], "up": [0, 1, 0], "projection": "perspective", "fov": 35},
                 "butterfly_lace": {"eye": [0.6, -3.2, 5.0], "target": [0, 0, 0], "up": [0, 1, 0], "projection": "perspective", "fov": 35}}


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
    for name, make in (("leaf", leaf), ("butterfly", butterfly), ("cat_mask", cat_mask), ("gecko", gecko),
                       ("baymax", baymax), ("bag", bag), ("butterfly_lace", butterfly_lace),
                       ("duck", duck)):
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
