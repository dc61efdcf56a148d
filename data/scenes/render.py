#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes and renders libcatageo's sample scenes with POV-Ray.

Every scene is a robot whose single effective viewpoint F1 is 0.70 m above
the floor, seen through a real mirror:

  * hyperbolic: a hyperboloid with focal distance d = 0.10 m and latus rectum
    4p = 0.32/3 m (a = 0.03 m, b = 0.04 m, c = 0.05 m; xi = 15/17,
    psi = 23/17) and a pinhole of focal length 420 px at its outer focus F2;
  * parabolic: a paraboloid with latus rectum 4p = 0.05 m seen by an
    orthographic camera of 10000 px/m (xi = 1, gamma = 2 p s = 250 px).

For each scene NAME this writes NAME.pov (colour), NAME_label.pov (flat
colours: free floor white, everything else black), renders both to
NAME.png and NAME_label.png at 800x600, and writes NAME.yaml (the
calibration derived from the mirror geometry) and NAME.json (the free
floor polygons, obstacle footprints and a start and goal on the floor, in
metres in the sphere frame: x = image columns, y = image rows, z down).

POV-Ray frame: y up, F1 at the origin, the floor the plane y = -0.70. The
camera looks up (+y) with `right x*W up -z*H`, so image columns follow +x and
rows follow +z; the sphere frame is (x, z, -y) of POV-Ray's.

Usage: python3 data/scenes/render.py [--only NAME] [--no-render]
Needs POV-Ray 3.7 (Debian package povray) to render; renders are
single-threaded. POV-Ray stamps its PNGs with the render date, so a
re-render repeats the pixels, not the files' bytes.
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
W, H = 800, 600
CX, CY = (W - 1) / 2.0, (H - 1) / 2.0   # POV-Ray's principal point
FLOOR = 0.70                            # viewpoint height above the floor [m]
BODY_RADIUS, BODY_TOP = 0.06, -0.12     # the robot's mast, seen as the blind spot

# --- mirrors ---------------------------------------------------------------

def conic(form, xx, yy, zz, y, k, wrap=False):
    """The surface xx x^2 + yy y^2 + zz z^2 + y y + k = 0 as POV-Ray text (an
    open brace, for the clipped_by and material that follow): a quadric (a
    line break after the cross terms when wrap) or a poly. POV-Ray 3.7 bounds
    a clipped paraboloid quadric by a box too small for it (the parabolic
    mirror below showed only a square of +-209 px of its 285 px circle); a
    poly is bounded by its clipping cylinder. The hyperbolic mirror stays a
    quadric: as a poly its labels are the same but a few antialiased pixels
    of the colour render change."""
    if form == "quadric":
        return (f"quadric {{\n  <{xx:.10g}, {yy:.10g}, {zz:.10g}>, <0, 0, 0>,{chr(10) + ' ' if wrap else ''} "
                f"<0, {y:.10g}, 0>, {k:.10g}")
    # poly order 2: x^2, xy, xz, x, y^2, yz, y, z^2, z, 1
    return f"poly {{ 2, <{xx:.10g}, 0, 0, 0, {yy:.10g}, 0, {y:.10g}, {zz:.10g}, 0, {k:.10g}>"


def hyperbolic_mirror():
    d, latus = 0.10, 0.32 / 3.0
    p = latus / 4.0
    n = math.sqrt(d * d + 4 * p * p)
    xi, psi = d / n, (d + 2 * p) / n
    f = 420.0
    gamma = f * (psi - xi)
    c = d / 2.0
    a = 0.03
    b = math.sqrt(c * c - a * a)
    assert abs(2 * b * b / a - latus) < 1e-12
    rim_px = 287.0
    # The mirror's edge: where the pinhole's ray at rim_px meets the sheet.
    t = rim_px / f
    lo, hi = 0.0, 1.0
    for _ in range(200):
        s = 0.5 * (lo + hi)
        y, r = -d + s, s * t
        if ((y + c) / a) ** 2 - (r / b) ** 2 - 1 > 0 and y > -c:
            hi = s
        else:
            lo = s
    y_rim, r_rim = -d + hi, hi * t
    pov = f"""
#declare Mirror = {conic("quadric", -1 / b**2, 1 / a**2, -1 / b**2, 2 * c / a**2, c**2 / a**2 - 1, wrap=True)}
  clipped_by {{ cylinder {{ <0, {-c:.10g}, 0>, <0, {y_rim:.10g}, 0>, {r_rim:.10g} }} }}
  pigment {{ rgb 0 }} finish {{ ambient 0 diffuse 0 specular 0 reflection {{ 1 }} }}
}}
camera {{ perspective location <0, {-d:.10g}, 0> direction <0, {f:.10g}, 0>
          right <{W}, 0, 0> up <0, 0, {-H}> }}
"""
    return dict(kind="hyperbolic", xi=xi, gamma=gamma, rim=rim_px, pov=pov,
                note=f"hyperboloid d = {d} m, 4p = {latus:.6g} m, pinhole f = {f} px at its outer focus")


def parabolic_mirror():
    latus = 0.05
    p = latus / 4.0
    s = 10000.0
    gamma = 2 * p * s
    rim_px = 285.0
    r_rim = rim_px / s
    y_rim = r_rim**2 / (4 * p) - p
    pov = f"""
#declare Mirror = {conic("poly", 1 / (4 * p), 0, 1 / (4 * p), -1, -p)}
  clipped_by {{ cylinder {{ <0, {-p - 1e-6:.10g}, 0>, <0, {y_rim:.10g}, 0>, {r_rim:.10g} }} }}
  pigment {{ rgb 0 }} finish {{ ambient 0 diffuse 0 specular 0 reflection {{ 1 }} }}
}}
camera {{ orthographic location <0, -0.11, 0> direction <0, 0.001, 0>
          right <{W / s:.10g}, 0, 0> up <0, 0, {-H / s:.10g}> }}
"""
    return dict(kind="parabolic", xi=1.0, gamma=gamma, rim=rim_px, pov=pov,
                note=f"paraboloid 4p = {latus} m, orthographic camera {s:g} px/m")


def blind_radius(m):
    """Image radius of the mast's top edge, plus a 3 px margin."""
    x, z = BODY_RADIUS, -BODY_TOP
    n = math.hypot(x, z)
    sx, sz = x / n, z / n
    return m["gamma"] * sx / (sz + m["xi"]) + 3.0

# --- scene pieces ----------------------------------------------------------

Y0 = -FLOOR


def rgb(c):
    return f"rgb <{c[0]:.4g}, {c[1]:.4g}, {c[2]:.4g}>"


class Scene:
    def __init__(self, name, mirror, outdoor, title):
        self.name, self.mirror, self.outdoor, self.title = name, mirror, outdoor, title
        self.objects = []      # (pov geometry, colour texture, is_free)
        self.free = []         # free floor rectangles [x0, z0, x1, z1]
        self.footprints = []   # obstacle footprints: ("box", x0, z0, x1, z1) or ("disc", x, z, r)
        self.start = self.goal = None

    def add(self, geometry, texture, free=False):
        self.objects.append((geometry, texture, free))

    def ground(self, colour, texture="bumps 0.3 scale 0.05"):
        self.add(f"plane {{ y, {Y0 - 0.002} }}",
                 f"pigment {{ {rgb(colour)} }} normal {{ {texture} }}")

    def free_floor(self, x0, z0, x1, z1, colour, pattern):
        self.free.append([x0, z0, x1, z1])
        self.add(f"box {{ <{x0}, {Y0 - 0.01}, {z0}>, <{x1}, {Y0}, {z1}> }}",
                 f"pigment {{ {pattern} color_map {{ [0 {rgb(colour)}] [1 {rgb([0.92 * c for c in colour])}] }} }}",
                 free=True)

    def box(self, x0, z0, x1, z1, height, colour, footprint=True):
        if footprint:
            self.footprints.append(["box", x0, z0, x1, z1])
        self.add(f"box {{ <{x0}, {Y0 - 0.01}, {z0}>, <{x1}, {Y0 + height}, {z1}> }}",
                 f"pigment {{ {rgb(colour)} }}")

    def cylinder(self, x, z, r, height, colour):
        self.footprints.append(["disc", x, z, r])
        self.add(f"cylinder {{ <{x}, {Y0 - 0.01}, {z}>, <{x}, {Y0 + height}, {z}>, {r} }}",
                 f"pigment {{ {rgb(colour)} }}")

    def pov(self, label):
        out = ["// Generated by render.py: " + self.title, "#version 3.7;",
               "global_settings { assumed_gamma 1.0 ambient_light rgb 1 max_trace_level 8 }"]
        out.append(self.mirror["pov"])
        out.append("object { Mirror }")
        # The robot's mast below the camera: the central blind spot.
        mast = f"cylinder {{ <0, {Y0}, 0>, <0, {BODY_TOP}, 0>, {BODY_RADIUS} }}"
        if label:
            out.append("background { rgb 0 }")
            out.append(f"{mast} pigment {{ rgb 0 }} finish {{ ambient 1 diffuse 0 }} }}".replace("} pigment", " pigment", 1))
            for geometry, _, free in self.objects:
                colour = "rgb 1" if free else "rgb 0"
                out.append(geometry[:-1] + f" pigment {{ {colour} }} finish {{ ambient 1 diffuse 0 specular 0 }} }}")
        else:
            if self.outdoor:
                out.append("sky_sphere { pigment { gradient y color_map { [0 rgb <0.85, 0.9, 1>] [1 rgb <0.3, 0.5, 0.9>] } } }")
                out.append("light_source { <30, 60, 20> rgb 1.0 shadowless }")
            else:
                out.append("background { rgb <0.2, 0.2, 0.2> }")
                out.append("light_source { <0.5, 1.5, 0.3> rgb 0.9 shadowless }")
            out.append("light_source { <-20, 30, -10> rgb 0.4 shadowless }")
            out.append(mast[:-1] + " pigment { rgb <0.15, 0.15, 0.17> } finish { ambient 0.3 diffuse 0.7 } }")
            for geometry, texture, _ in self.objects:
                out.append(geometry[:-1] + f" texture {{ {texture} finish {{ ambient 0.35 diffuse 0.65 }} }} }}")
        return "\n".join(out) + "\n"


def corridor():
    s = Scene("corridor_indoor_hyperbolic", hyperbolic_mirror(), False,
              "a straight indoor corridor, 1.6 m wide, closed at 5 m")
    s.free_floor(-0.8, -5.0, 0.8, 5.0, [0.80, 0.70, 0.52], "granite scale 0.3")
    s.ground([0.3, 0.3, 0.3])
    for x0, x1 in ((-1.0, -0.8), (0.8, 1.0)):
        s.box(x0, -5.2, x1, 5.2, 2.5, [0.45, 0.55, 0.72], footprint=False)
    for z0, z1 in ((-5.2, -5.0), (5.0, 5.2)):
        s.box(-1.0, z0, 1.0, z1, 2.5, [0.62, 0.42, 0.38], footprint=False)
    s.add(f"box {{ <-1.2, {Y0 + 2.5}, -5.5>, <1.2, {Y0 + 2.6}, 5.5> }}", "pigment { rgb <0.9, 0.9, 0.88> }")
    s.start, s.goal = [0.3, -2.5], [-0.3, 3.0]
    return s


def crossroads():
    s = Scene("crossroads_outdoor_parabolic", parabolic_mirror(), True,
              "an outdoor crossroads of two 2.4 m asphalt roads in a lawn, hedges at 4.5 m")
    grey = [0.42, 0.42, 0.44]
    s.free_floor(-1.2, -4.5, 1.2, 4.5, grey, "granite scale 0.2")
    s.free_floor(-4.5, -1.2, -1.2, 1.2, grey, "granite scale 0.2")
    s.free_floor(1.2, -1.2, 4.5, 1.2, grey, "granite scale 0.2")
    s.ground([0.25, 0.55, 0.18], "bumps 0.6 scale 0.02")
    hedge = [0.10, 0.30, 0.08]
    for z0, z1 in ((-4.9, -4.5), (4.5, 4.9)):
        s.box(-5.0, z0, 5.0, z1, 1.0, hedge, footprint=False)
    for x0, x1 in ((-4.9, -4.5), (4.5, 4.9)):
        s.box(x0, -4.5, x1, 4.5, 1.0, hedge, footprint=False)
    s.start, s.goal = [-3.2, 0.4], [0.5, 3.2]
    return s


def hall():
    s = Scene("obstacles_indoor_parabolic", parabolic_mirror(), False,
              "an indoor hall, 7 m square, with boxes and round pillars standing on the floor")
    s.free_floor(-3.5, -3.5, 3.5, 3.5, [0.55, 0.68, 0.60], "granite scale 0.4")
    s.ground([0.3, 0.3, 0.3])
    wall = [0.85, 0.82, 0.70]
    for x0, z0, x1, z1 in ((-3.7, -3.7, 3.7, -3.5), (-3.7, 3.5, 3.7, 3.7), (-3.7, -3.5, -3.5, 3.5), (3.5, -3.5, 3.7, 3.5)):
        s.box(x0, z0, x1, z1, 2.4, wall, footprint=False)
    s.box(0.9, -0.4, 1.5, 0.5, 0.8, [0.55, 0.30, 0.15])
    s.box(-1.8, 1.2, -1.0, 1.7, 0.6, [0.20, 0.25, 0.60])
    s.cylinder(-0.9, -1.3, 0.25, 1.5, [0.70, 0.15, 0.15])
    s.cylinder(1.6, 2.0, 0.3, 1.2, [0.85, 0.80, 0.20])
    s.start, s.goal = [2.2, -1.5], [-2.4, -0.3]
    return s


def plaza():
    s = Scene("obstacles_outdoor_hyperbolic", hyperbolic_mirror(), True,
              "an outdoor paved plaza, 6 m square, in a lawn, with tree trunks and benches")
    s.free_floor(-3.0, -3.0, 3.0, 3.0, [0.78, 0.76, 0.72], "granite scale 0.25")
    s.ground([0.25, 0.55, 0.18], "bumps 0.6 scale 0.02")
    s.cylinder(1.2, 0.8, 0.22, 2.5, [0.40, 0.26, 0.13])
    s.cylinder(-1.4, -1.0, 0.18, 2.5, [0.40, 0.26, 0.13])
    s.box(-0.6, 1.3, 0.6, 1.7, 0.45, [0.25, 0.20, 0.45])
    s.box(1.2, -2.0, 1.6, -0.9, 0.45, [0.25, 0.20, 0.45])
    s.start, s.goal = [2.2, -0.3], [-1.8, -2.0]
    return s


SCENES = [corridor, crossroads, hall, plaza]


def calibration_yaml(s):
    m = s.mirror
    return f"""%YAML:1.0
---
# {s.title}; {m['note']}.
# Derived from the mirror geometry by render.py; the viewpoint is {FLOOR} m above the floor.
model: unified
mirror: {m['kind']}
image_width: {W}
image_height: {H}
xi: {m['xi']:.17g}
fx: {m['gamma']:.17g}
fy: {m['gamma']:.17g}
cx: {CX}
cy: {CY}
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: {blind_radius(m):.6g}
rim_radius: {m['rim']}
floor_height: {FLOOR}
"""


def render(pov, png, antialias):
    # -MB: POV-Ray 3.7's automatic bounding changes pixels of the clipped
    # mirror seen by the orthographic camera. +WT1: one render thread.
    args = ["povray", f"+I{pov}", f"+O{png}", f"+W{W}", f"+H{H}", "+FN", "-D", "-V", "+Q9", "-MB", "+WT1"]
    args += ["+A0.1", "+AM2", "+R3"] if antialias else ["-A"]
    subprocess.run(args, check=True, cwd=HERE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", help="render only this scene")
    ap.add_argument("--no-render", action="store_true", help="write the files, do not render")
    args = ap.parse_args()
    for make in SCENES:
        s = make()
        if args.only and s.name != args.only:
            continue
        with open(os.path.join(HERE, s.name + ".pov"), "w") as f:
            f.write(s.pov(label=False))
        with open(os.path.join(HERE, s.name + "_label.pov"), "w") as f:
            f.write(s.pov(label=True))
        with open(os.path.join(HERE, s.name + ".yaml"), "w") as f:
            f.write(calibration_yaml(s))
        with open(os.path.join(HERE, s.name + ".json"), "w") as f:
            json.dump(dict(name=s.name, title=s.title, mirror=s.mirror["kind"], outdoor=s.outdoor,
                           floor_height=FLOOR, frame="sphere frame: x = image columns, y = image rows, z down [m]",
                           free_rectangles=s.free, obstacle_footprints=s.footprints,
                           start=s.start, goal=s.goal), f, indent=2)
            f.write("\n")
        if not args.no_render:
            print(f"rendering {s.name} ...", file=sys.stderr)
            render(s.name + ".pov", s.name + ".png", True)
            render(s.name + "_label.pov", s.name + "_label.png", False)


if __name__ == "__main__":
    main()
