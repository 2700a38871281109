"""A procedural steam locomotive, like figure 1 of the ShapeShop paper: a boiler swept from a
circle, a chimney and a dome revolved from profiles, a cab swept from its side outline with
windows cut out, a tapered cow-catcher, and six driving wheels (tori and hubs) joined by a
coupling rod. `--frame N` turns the wheels and moves the rod (12 frames a revolution).

    blot ink scenes/python/steam_train.py -o train.svg
    blot render scenes/python/steam_train.py -o train.png
"""
import math

import blot

IRON, BRASS, RED, WOOD = (0.16, 0.17, 0.2), (0.8, 0.62, 0.25), (0.62, 0.12, 0.1), (0.45, 0.3, 0.18)
GAUGE = 0.62          # half the distance between the two sides' wheels
WHEEL_R = 0.46        # wheel radius (to the centre of the tyre)
ANGLE = 2 * math.pi * blot.frame / 12


def circle(r, n=24, cx=0.0, cy=0.0):
    return [[cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n)] for k in range(n)]


# The plane whose normal is +x (curves drawn looking along -x): x_axis = -z, y_axis = +y.
FACING_X = dict(x_axis=(0, 0, -1), y_axis=(0, 1, 0))


def boiler():
    barrel = blot.sweep([circle(0.55)], 3.0, origin=(0.35, 1.05, 0), caps="round", name="boiler",
                        color=RED, **FACING_X)
    smokebox = blot.disc(0.5, center=(1.85, 1.05, 0), normal=(1, 0, 0), radius=0.32, name="smokebox door",
                         color=IRON)
    bands = [blot.ring(0.56, center=(x, 1.05, 0), normal=(1, 0, 0), radius=0.09, name=f"band {i}", color=BRASS)
             for i, x in enumerate((-0.7, 0.35, 1.4))]
    return blot.blend(barrel, smokebox, name="boiler and smokebox"), bands


def chimney():
    # The profile, revolved about the plane's y axis: a flared stack on a short base.
    profile = [[0, 0], [0.2, 0], [0.15, 0.35], [0.17, 0.55], [0.3, 0.75], [0.3, 0.85], [0, 0.85]]
    return blot.revolution([profile], origin=(1.45, 1.45, 0), name="chimney", color=IRON)


def dome():
    bump = blot.point((0.45, 1.55, 0), 0.75, name="steam dome", color=BRASS)
    return blot.taper(bump, 0.35, axis=(0, 1, 0), name="tapered dome").translate((0, 0.1, 0))


def cab():
    # The cab's side outline (x to the front, y up) swept across the engine, windows cut out.
    outline = [[-1.95, 0.55], [-0.75, 0.55], [-0.75, 2.15], [-1.05, 2.35], [-1.65, 2.35], [-1.95, 2.15]]
    body = blot.sweep([outline], 1.45, caps="sharp", name="cab", color=RED)
    windows = [blot.sweep([circle(0.17, 16, cx=-1.35, cy=1.75)], 2.0, caps="sharp", name="side windows"),
               blot.sweep([circle(0.15, 16, cx=0.35, cy=1.8)], 1.5, caps="sharp", origin=(-1.35, 0, 0),
                          name="front window", **FACING_X)]
    roof = blot.disc(0.85, center=(-1.35, 2.38, 0), normal=(0, 1, 0), radius=0.16, name="roof", color=IRON)
    return blot.union(blot.difference(body, *windows, name="cab with windows"), roof, name="cab and roof")


def wheels():
    parts = []
    for i, x in enumerate((-1.15, 0.0, 1.15)):
        for side in (-1, 1):
            z = side * GAUGE
            tyre = blot.ring(WHEEL_R, center=(x, WHEEL_R, z), normal=(0, 0, 1), radius=0.2, name=f"tyre {i}{side:+d}")
            hub = blot.disc(0.12, center=(x, WHEEL_R, z), normal=(0, 0, 1), radius=0.16, name=f"hub {i}{side:+d}")
            spokes = [blot.segment((x, WHEEL_R, z),
                                   (x + WHEEL_R * math.cos(ANGLE + k * math.pi / 3),
                                    WHEEL_R + WHEEL_R * math.sin(ANGLE + k * math.pi / 3), z), radius=0.09)
                      for k in range(6)]
            parts.append(blot.union(tyre, blot.blend(hub, *spokes, name="hub and spokes"),
                                    name=f"wheel {i}{side:+d}", color=IRON))
    # The coupling rods: one crank radius off the axles, turning with the wheels.
    crank = (0.24 * math.cos(ANGLE), 0.24 * math.sin(ANGLE))
    for side in (-1, 1):
        z = side * (GAUGE + 0.14)
        parts.append(blot.segment((-1.15 + crank[0], WHEEL_R + crank[1], z), (1.15 + crank[0], WHEEL_R + crank[1], z),
                                  radius=0.1, name=f"coupling rod {side:+d}", color=BRASS))
    return blot.union(parts, name="running gear")


def chassis():
    frame = blot.sweep([[[-2.1, 0.45], [2.15, 0.45], [2.15, 0.62], [-2.1, 0.62]]], 1.1, caps="sharp",
                       name="footplate", color=WOOD)
    catcher = blot.sweep([[[1.95, 0.62], [2.55, 0.05], [1.95, 0.05]]], 1.0, caps="sharp", name="cow catcher",
                         color=IRON)
    buffers = [blot.segment((2.05, 0.55, z), (2.35, 0.55, z), radius=0.22, name="buffer") for z in (-0.4, 0.4)]
    return blot.union(frame, blot.taper(catcher, 0.25, axis=(0, 1, 0), name="tapered catcher"), *buffers,
                      name="chassis")


barrel, bands = boiler()
engine = blot.blend(barrel, chimney(), dome(), name="boiler, chimney and dome")
scene = blot.Scene(
    blot.union(engine, *bands, cab(), chassis(), wheels(), name="steam engine"),
    camera=blot.Camera(eye=(5.2, 3.4, 7.4), target=(0.1, 1.0, 0), fov=36),
    style={"particles": 12000, "width_by": "depth", "hatch_direction": "max"})
