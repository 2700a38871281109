#!/usr/bin/env python3
"""Writes scenes/gremlin.json: the "gremlin-class" benchmark scene.

The seed paper's figure 11 is a gremlin built from 64 primitives and 38 composition
operators. This script builds a creature of at least that size from skeletal primitives:
a blended body, a head with CSG eye sockets, mouth and nostrils, tapered ears with hollowed
fronts, bent and tapered horns, arms with blended knuckled fingers, legs with toes and
lens-shaped claws (intersections), and a twisted, bent tail with spikes and a spade.
Every operator kind is used (blend, union, intersection, difference, ricci, bounded_blend),
and so is every warp (transform, twist, taper, bend).

Deterministic and stdlib only:   python3 scenes/tools/make_gremlin.py [OUTPUT]
(default OUTPUT: scenes/gremlin.json next to this folder). Coordinates: y up, the creature
faces +z, it stands on y = -2.82 and fits in roughly [-3, 3]^3.
"""
import json
import math
import os
import sys

# ---- small vector helpers -----------------------------------------------------------------


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def mul(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def norm(a):
    length = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    return [a[0] / length, a[1] / length, a[2] / length]


def r(v):
    """Rounds coordinates so that the file is short and stable."""
    if isinstance(v, list):
        return [r(x) for x in v]
    x = round(v, 4)
    return 0.0 if x == 0 else x


# ---- colours ---------------------------------------------------------------------------------

SKIN = [0.42, 0.58, 0.32]
BELLY = [0.78, 0.72, 0.48]
EAR_INSIDE = [0.86, 0.56, 0.56]
EYE_WHITE = [0.95, 0.93, 0.85]
PUPIL = [0.08, 0.06, 0.05]
SOCKET = [0.25, 0.2, 0.15]
MOUTH = [0.45, 0.1, 0.1]
TOOTH = [0.96, 0.95, 0.88]
HORN = [0.88, 0.82, 0.66]
CLAW = [0.22, 0.18, 0.14]
TAIL_SPIKE = [0.3, 0.42, 0.22]

# ---- node constructors ---------------------------------------------------------------------


def node(kind, name, color=None, transform=None, **params):
    n = {"type": kind, "name": name}
    for k, v in params.items():
        n[k] = r(v) if isinstance(v, (list, float)) and k != "points" else v
    if "points" in params:
        n["points"] = [r(p) for p in params["points"]]
    if color is not None:
        n["color"] = color
    if transform is not None:
        n["transform"] = transform
    return n


def point(name, center, radius, color=SKIN, transform=None):
    return node("point", name, color, transform, center=center, radius=radius)


def segment(name, a, b, radius, color=SKIN):
    return node("segment", name, color, None, a=a, b=b, radius=radius)


def disc(name, center, normal, disc_radius, radius, color=SKIN):
    return node("disc", name, color, None, center=center, normal=normal, disc_radius=disc_radius,
                radius=radius)


def polyline(name, points, radius, color=SKIN):
    return node("polyline", name, color, None, points=points, radius=radius)


def op(kind, name, children, color=None, transform=None, **params):
    n = node(kind, name, color, transform, **params)
    n["children"] = children
    return n


def side_name(s):
    return "left" if s > 0 else "right"  # the creature's own left is +x (it faces +z)


# ---- the parts -------------------------------------------------------------------------------


def torso():
    return op("blend", "torso", [
        point("pelvis", [0, -0.6, 0], 1.7),
        point("belly", [0, -0.15, 0.12], 1.8),
        point("chest", [0, 0.45, 0], 1.55),
        segment("spine", [0, -0.6, -0.12], [0, 0.6, -0.12], 1.25),
        disc("belly patch", [0, -0.2, 0.7], [0, 0.15, 1], 0.32, 0.5, BELLY),
    ], color=None)


def toe(s, i, foot_x, off):
    base = [foot_x + s * off, -2.42, 0.72]
    tip = [foot_x + s * off * 1.7, -2.47, 1.08]
    nail = add(tip, [0, 0.01, 0.13])
    return op("union", "%s toe %d" % (side_name(s), i + 1), [
        segment("%s toe %d bone" % (side_name(s), i + 1), base, tip, 0.42),
        op("intersection", "%s toe %d claw" % (side_name(s), i + 1), [
            point("claw top", add(nail, [0, 0.07, 0]), 0.5, None),
            point("claw bottom", add(nail, [0, -0.07, 0]), 0.5, None),
        ], color=CLAW),
    ])


def leg(s):
    x = 0.6 * s
    upper = op("blend", "%s thigh and shin" % side_name(s), [
        segment("%s thigh" % side_name(s), [0.42 * s, -0.85, 0], [x, -1.55, 0.3], 0.8),
        point("%s knee" % side_name(s), [x, -1.55, 0.3], 0.75),
        segment("%s shin" % side_name(s), [x, -1.55, 0.3], [0.62 * s, -2.2, 0.08], 0.65),
    ])
    foot = op("blend", "%s foot" % side_name(s), [
        point("%s sole" % side_name(s), [0, 0, 0], 0.95,
              transform={"translate": r([0.62 * s, -2.36, 0.3]), "scale": [1.0, 0.5, 1.5]}),
    ] + [toe(s, i, 0.62 * s, off) for i, off in enumerate([-0.2, 0.0, 0.2])])
    return op("bounded_blend", "%s ankle" % side_name(s), [upper, foot], angle=30)


def finger(s, name, base, d1, d2, l1, l2, radius):
    mid = add(base, mul(norm(d1), l1))
    tip = add(mid, mul(norm(d2), l2))
    return op("blend", "%s %s" % (side_name(s), name), [
        segment("%s %s proximal" % (side_name(s), name), base, mid, radius),
        segment("%s %s distal" % (side_name(s), name), mid, tip, radius * 0.88),
    ])


def arm(s):
    shoulder = [0.72 * s, 0.55, 0]
    elbow = [1.2 * s, -0.05, 0.2]
    wrist = [1.35 * s, -0.45, 0.75]
    palm = [1.38 * s, -0.56, 0.92]
    upper = op("blend", "%s arm" % side_name(s), [
        point("%s shoulder" % side_name(s), shoulder, 0.95),
        segment("%s upper arm" % side_name(s), [0.75 * s, 0.55, 0], elbow, 0.62),
        point("%s elbow" % side_name(s), elbow, 0.62),
        segment("%s forearm" % side_name(s), elbow, wrist, 0.55),
    ])
    fingers = []
    for i, lateral in enumerate([0.2, 0.0, -0.2]):
        base = add(palm, [lateral * s, -0.08, 0.18])
        d1 = [lateral * s * 1.6, -0.35, 1.0]
        d2 = [lateral * s * 1.2, -1.0, 0.55]
        fingers.append(finger(s, "finger %d" % (i + 1), base, d1, d2, 0.38, 0.32, 0.27))
    thumb_base = add(palm, [-0.2 * s, 0.05, 0.08])
    fingers.append(finger(s, "thumb", thumb_base, [-0.6 * s, 0.2, 0.8], [-0.2 * s, -0.3, 1.0],
                          0.22, 0.2, 0.32))
    hand = op("blend", "%s hand" % side_name(s), [
        point("%s palm" % side_name(s), [0, 0, 0], 0.75,
              transform={"translate": r(palm), "scale": [1.0, 0.62, 1.0]}),
    ] + fingers)
    return op("bounded_blend", "%s wrist" % side_name(s), [upper, hand], angle=30)


def tail():
    pts = [[0, 0, 0], [0, -0.15, -0.6], [0, -0.1, -1.2], [0, 0.1, -1.8], [0, 0.25, -2.2]]
    spikes = []
    for i, (y, z) in enumerate([(-0.14, -0.55), (-0.12, -1.1), (0.05, -1.65)]):
        spikes.append(segment("tail spike %d" % (i + 1), [0, y + 0.12, z], [0, y + 0.45, z - 0.16],
                              0.34, TAIL_SPIKE))
    spade = op("intersection", "tail spade", [
        point("spade left half", [0.18, 0.28, -2.42], 0.8, None),
        point("spade right half", [-0.18, 0.28, -2.42], 0.8, None),
    ], color=TAIL_SPIKE)
    body = op("blend", "tail", [polyline("tail tube", pts, 0.55)] + spikes + [spade])
    twisted = op("twist", "tail spikes spiral", [body], axis=[0, 0, 1], rate=0.9)
    return op("bend", "tail curls up", [twisted], axis=[0, 0, -1], direction=[0, 1, 0], rate=0.6,
              range=[0.2, 2.6], transform={"translate": [0, -0.85, -0.5]})


def ear(s):
    # Built along +x from its root at the local origin, then mirrored for the right ear.
    flap = op("blend", "%s ear flap" % side_name(s), [
        disc("%s ear membrane" % side_name(s), [0.85, 0, 0], [0, 0, 1], 0.5, 0.6),
        segment("%s ear ridge" % side_name(s), [0, 0, -0.08], [1.5, 0, -0.08], 0.45),
    ])
    hollow = disc("%s ear hollow" % side_name(s), [0.9, 0, 0.3], [0, 0, 1], 0.36, 0.45, EAR_INSIDE)
    cut = op("difference", "%s ear" % side_name(s), [flap, hollow])
    transform = {"translate": r([0.72 * s, 0.12, -0.12]),
                 "rotate": {"axis": [0, 0, 1], "angle": 22 * s},
                 "scale": [1.0 * s, 1.0, 1.0]}
    return op("taper", "%s ear narrows to its tip" % side_name(s), [cut], axis=[1, 0, 0],
              rate=0.55, transform=transform)


def horn(s):
    # Bent first and tapered second: the bend's child (the bare segment) then stays well
    # inside the bend's radius of curvature, which keeps the field's Lipschitz bound small.
    bone = segment("%s horn" % side_name(s), [0, 0, 0], [0, 0.75, 0], 0.45, HORN)
    bent = op("bend", "%s horn curves out and back" % side_name(s), [bone], axis=[0, 1, 0],
              direction=[s, 0, -0.4], rate=1.1, range=[0, 0.8])
    return op("taper", "%s horn tapers" % side_name(s), [bent], axis=[0, 1, 0], rate=0.9,
              transform={"translate": r([0.34 * s, 0.72, 0.05])})


def eye(s):
    c = [0.36 * s, 0.12, 0.66]
    return op("union", "%s eye" % side_name(s), [
        point("%s eyeball" % side_name(s), c, 0.8, EYE_WHITE),
        point("%s pupil" % side_name(s), add(c, [0.02 * s, 0.0, 0.28]), 0.3, PUPIL),
    ])


def head():
    skull = op("blend", "skull", [
        point("cranium", [0, 0, 0], 2.0),
        point("snout", [0, -0.3, 0.72], 1.15),
        point("left cheek", [0.48, -0.32, 0.42], 0.95),
        point("right cheek", [-0.48, -0.32, 0.42], 0.95),
        segment("brow", [-0.42, 0.3, 0.55], [0.42, 0.3, 0.55], 0.62),
        segment("jaw", [-0.38, -0.52, 0.42], [0.38, -0.52, 0.42], 0.7),
    ])
    face = op("difference", "face", [
        skull,
        point("left eye socket", [0.36, 0.12, 0.8], 0.92, SOCKET),
        point("right eye socket", [-0.36, 0.12, 0.8], 0.92, SOCKET),
        polyline("grin", [[-0.44, -0.48, 1.06], [0, -0.6, 1.2], [0.44, -0.48, 1.06]], 0.36, MOUTH),
        point("left nostril", [0.12, -0.15, 1.34], 0.26, SOCKET),
        point("right nostril", [-0.12, -0.15, 1.34], 0.26, SOCKET),
    ])
    teeth = op("union", "teeth", [
        point("tooth %d" % (i + 1), [x, y, z], 0.27, TOOTH)
        for i, (x, y, z) in enumerate([(-0.28, -0.46, 1.1), (-0.1, -0.5, 1.18), (0.1, -0.5, 1.18),
                                       (0.28, -0.46, 1.1)])
    ])
    features = op("union", "eyes and teeth", [face, eye(1), eye(-1), teeth])
    eared = op("bounded_blend", "head and ears", [features, ear(1), ear(-1)], angle=25)
    horned = op("union", "horned head", [eared, horn(1), horn(-1)])
    return op("transform", "head (tilted)", [horned],
              transform={"translate": [0, 1.78, 0.12], "rotate": {"axis": [0, 0, 1], "angle": 8}})


def gremlin():
    lower = op("ricci", "torso and legs", [torso(), leg(1), leg(-1)], n=3)
    body = op("blend", "body", [
        lower, arm(1), arm(-1),
        segment("neck", [0, 0.8, 0], [0, 1.3, 0.08], 1.0),
        tail(),
    ])
    # Scaled and lowered so that it stands on y = -2.82 and fits in about [-3, 3]^3.
    return op("bounded_blend", "gremlin", [body, head()], angle=35,
              transform={"translate": [0, -0.3, 0], "scale": 0.95})


# ---- output ----------------------------------------------------------------------------------


def number(x):
    if isinstance(x, float) and x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return json.dumps(x)


def flat(v):
    if isinstance(v, dict):
        return "{" + ", ".join(json.dumps(k) + ": " + flat(x) for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(flat(x) for x in v) + "]"
    return number(v)


def dump_node(n, indent):
    """One line per primitive; operators open a children list indented below."""
    if "children" not in n:
        return flat(n)
    head = ", ".join(json.dumps(k) + ": " + flat(x) for k, x in n.items() if k != "children")
    pad = " " * (indent + 2)
    kids = ",\n".join(pad + dump_node(c, indent + 2) for c in n["children"])
    return "{" + head + ', "children": [\n' + kids + "\n" + " " * indent + "]}"


def strip_none(n):
    n = {k: v for k, v in n.items() if v is not None}
    if "children" in n:
        n["children"] = [strip_none(c) for c in n["children"]]
    return n


def count(n, kinds):
    own = 1 if n["type"] in kinds else 0
    return own + sum(count(c, kinds) for c in n.get("children", []))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "gremlin.json")
    root = strip_none(gremlin())
    camera = {"eye": [3.2, 1.5, 9.5], "target": [0, -0.15, 0], "up": [0, 1, 0],
              "projection": "perspective", "fov": 38}
    text = ("{\n"
            '  "format": "blot-scene",\n'
            '  "version": 1,\n'
            '  "camera": ' + flat(camera) + ",\n"
            '  "root": ' + dump_node(root, 2) + "\n}\n")
    json.loads(text)  # well-formed
    with open(out, "w") as f:
        f.write(text)
    prims = count(root, {"point", "segment", "disc", "ring", "polyline"})
    ops = count(root, {"blend", "union", "intersection", "difference", "ricci", "bounded_blend"})
    warps = count(root, {"transform", "twist", "taper", "bend"})
    print("%s: %d primitives, %d operators, %d warps" % (os.path.normpath(out), prims, ops, warps))


if __name__ == "__main__":
    main()
