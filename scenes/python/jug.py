"""The jug of scenes/jug.json, built in Python: a body of revolution from stacked discs, a lip
and a handle blended on, and a cavity cut out. `blot mesh scenes/python/jug.py -o jug.glb`."""
import blot

CLAY, HANDLE, INSIDE = (0.72, 0.45, 0.3), (0.62, 0.36, 0.24), (0.42, 0.26, 0.18)

# The profile: (height, radius of the skeletal disc) from the foot to the neck.
PROFILE = [(-1.4, 0.415), (-1.15, 0.721), (-0.85, 0.856), (-0.55, 0.934), (-0.25, 0.856), (0.05, 0.695),
           (0.35, 0.435), (0.62, 0.215), (0.88, 0.189), (1.12, 0.256)]


def slice_at(y, rho):
    return blot.disc(rho, center=(0, y, 0), normal=(0, 1, 0), radius=0.5, name=f"slice y={y:g}")


body = blot.blend([slice_at(y, rho) for y, rho in PROFILE],
                  blot.ring(0.42, center=(0, 1.22, 0), normal=(0, 1, 0), radius=0.34, name="lip"),
                  name="body of revolution (stacked discs)", color=CLAY)
handle = blot.ring(0.52, center=(0.98, 0.3, 0), normal=(0, 0, 1), radius=0.36, name="handle", color=HANDLE,
                   transform={"scale": [0.85, 1.1, 1]})
cavity = blot.blend(blot.segment((0, 2.2, 0), (0, -0.3, 0), radius=0.6, name="bore down the neck"),
                    blot.point((0, -0.55, 0), 1.65, name="hollow of the belly"),
                    name="cavity", color=INSIDE)

scene = blot.Scene(
    blot.difference(blot.blend(body, handle, name="solid jug"), cavity, name="jug"),
    camera=blot.Camera(eye=(2.2, 2.6, 6.2), target=(0.1, -0.05, 0), fov=35),
    style={"particles": 6000, "width_by": "tone", "hatch_direction": "max"})
