"""A Murex sea shell after Wyvill, Foster, Jepp, Schmidt, Sousa & Jorge,
"Sketch Based Construction and Rendering of Implicit Models", Fig. 4 (Murex cabritii):
a spindle-shaped body turned about its axis (a revolution of the profile), long spiny varices
along it (thin swept slabs and tapered tube spines), all twisted about the axis so the ridges
wind up the shell, and blended onto the body.
    blot ink scenes/python/murex.py -o murex.svg"""
import math

import blot

# 1. The body: the profile r(y) of the whorl and the long siphonal canal below it, revolved
#    about the y axis (a region touching the axis turns into a solid).
ys = [-2.4 + 4.0 * i / 60 for i in range(61)]


def radius(y):
    whorl = 0.95 * math.exp(-((y - 0.25) / 0.75) ** 2)       # the body whorl
    # The spire: smaller whorls stacked up to the apex.
    spire = 0.5 * max(0.0, 1 - (y - 0.8) / 0.8) * (0.85 + 0.15 * math.cos(14 * (y - 0.8))) if y > 0.8 else 0
    canal = 0.16 * max(0.0, 1 - abs(y + 1.4) / 1.1)          # the siphonal canal
    return max(whorl, spire, canal, 0.04)


profile = [[0, ys[0]]] + [[radius(y), y] for y in ys] + [[0, ys[-1]]]
body = blot.revolution([profile], grid=160, radius=0.25, name="body", color=(0.93, 0.88, 0.8))

# 2. Three varices at 120 degrees: a thin slab along the shell (a sweep of a lens-shaped
#    outline, as thin as its length allows) and a row of spines pointing out of it.
ridges = []
for k in range(3):
    a = 2 * math.pi * k / 3
    out = (math.cos(a), 0, math.sin(a))
    side = (-math.sin(a), 0, math.cos(a))
    # The ridge's outline in its plane: just outside the body's profile, highest at the whorl.
    ts = [-1.6 + 2.6 * i / 40 for i in range(41)]
    lens = [[0.0, ts[0]]] + [[radius(t) + 0.22 * math.sin(math.pi * (t + 1.6) / 2.6), t] for t in ts[1:-1]] + [[0.0, ts[-1]]]
    ridges.append(blot.sweep([lens], 0.06, caps="round", origin=(0, 0, 0), x_axis=out, y_axis=(0, 1, 0), grid=96,
                             radius=0.08, name=f"varix {k + 1}"))
    for j in range(6):
        y = -1.1 + 0.38 * j
        r0 = radius(y) - 0.08  # the root inside the body, so the spine grows out of it
        length = 0.35 + 0.25 * math.sin(math.pi * j / 5)
        root = (out[0] * r0, y, out[2] * r0)
        tip = (out[0] * (r0 + length), y + 0.12, out[2] * (r0 + length))
        ridges.append(blot.polyline([root, tip], 0.12, radii=[0.12, 0.05], name=f"spine {k + 1}.{j + 1}"))

# 3. Twisted about the axis (0.5 rad per unit: the ridges wind up the shell), blended on.
varices = blot.twist(blot.union(ridges, name="varices and spines"), 0.5, axis=(0, 1, 0), name="the spiral")
scene = blot.Scene(blot.blend(body, varices, name="Murex shell"),
                   camera=blot.Camera(eye=(4.2, 1.2, 5.2), target=(0, -0.3, 0), fov=35))
