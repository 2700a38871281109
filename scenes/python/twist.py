"""scenes/twist.json in Python: a square bar (three slabs intersected), and the same bar
twisted about y. With --frame N the twist rate grows by 0.1 rad per unit each frame, for an
animation: `for f in $(seq 0 10); do blot render scenes/python/twist.py --frame $f -o t$f.png; done`."""
import blot


def bar(color, name):
    slab = lambda normal, rho, radius, label: blot.disc(rho, center=(0, 0, 0), normal=normal, radius=radius,
                                                        name=label)
    return blot.intersection(slab((1, 0, 0), 2.2, 0.8807, "x slab"),
                             slab((0, 0, 1), 2.2, 0.8807, "z slab"),
                             slab((0, 1, 0), 1, 3.3025, "y slab"), name=name, color=color)


rate = 0.7 + 0.1 * blot.frame
scene = blot.Scene(
    blot.union(bar((0.7, 0.7, 0.7), "bar (not warped)").translate((-1.3, 0, 0)),
               blot.twist(bar((0.2, 0.65, 0.65), "bar"), rate, axis=(0, 1, 0),
                          name=f"twist about y, {rate:g} rad per unit").translate((1.3, 0, 0)),
               name="a bar, and the same bar twisted"),
    camera=blot.Camera(eye=(2.5, 2.5, 7.5), target=(0, 0, 0), fov=35))
