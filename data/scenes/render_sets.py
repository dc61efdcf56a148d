#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes, renders and checks libcatageo's free-space tuning and evaluation scenes.

Sixteen POV-Ray scenes, eight in tuning/ (the defaults may be chosen on
them, with the four samples of render.py) and eight in evaluation/ (held
back: never tune on them). Each scene NAME gets:

  NAME.pov, NAME_label.pov (and NAME_body.pov): the colour scene and its
      flat renders (free floor white; the robot's own body white);
  NAME.png or NAME.jpg: the frame as the camera delivers it, after the
      post-processing its NAME.json lists (crop, vignetting, grey, noise,
      JPEG), single-channel for the grey camera;
  NAME_label.png: 255 = drivable floor seen in the mirror (shadowed floor
      included), 0 = everything else;
  NAME_body.png (scenes with a robot body): 255 = the robot's or camera's
      own body;
  NAME.yaml: the calibration derived from the mirror and lens geometry
      (body_mask: NAME_body.png where there is a body);
  NAME.json: free floor, obstacle footprints, start and goal in metres of
      the sphere frame, the set, the conditions covered, the post-processing.

and sets.json lists every scene (the four samples too) with its set.

Geometry as in render.py: POV-Ray y up, the viewpoint F1 at the origin, the
floor the plane y = -h; the camera looks up with `right x*W up -z*H`, so
image columns follow +x and rows +z and the sphere frame is (x, z, -y).
POV-Ray's pixel (i, j) looks along (i - (W-1)/2, f, j - (H-1)/2): the
principal point is ((W-1)/2, (H-1)/2) of the rendered frame. A cropped scene
is rendered larger and cut, so its principal point moves by exactly the
crop offset.

After rendering, every scene is checked (any failure stops with an error):
labels and body masks are exactly 0/255 and never overlap; every label
pixel, lifted to the floor with the calibration, is the floor point its ray
met in POV-Ray (a fourth, transient render colours the floor by its
coordinates) and lies on the free floor outside every footprint; listed
probe points project onto label (and body) pixels of the expected value;
start and goal project onto the same free component; a crop keeps the
calibration consistent with the full frame.

Usage: python3 data/scenes/render_sets.py [--only NAME] [--no-render] [--check-only] [--table]
Needs POV-Ray 3.7 (Debian package povray), python3-numpy and python3-opencv.
Renders are single-threaded (+WT1); the same command gives the same files.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import cv2

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True   # no __pycache__ beside the data
import render as samples  # noqa: E402  (render.py: the four bundled samples)

# --- mirrors ---------------------------------------------------------------


def hyperbolic(d, latus, f, rim_px):
    """A hyperboloid with focal distance d and latus rectum 4p = latus [m],
    seen by a pinhole of focal length f [px] at its outer focus F2 = (0, -d, 0);
    its edge is where the pinhole's ray at rim_px meets the sheet.
    The same construction as render.hyperbolic_mirror()."""
    p = latus / 4.0
    n = math.sqrt(d * d + 4 * p * p)
    xi, psi = d / n, (d + 2 * p) / n
    gamma = f * (psi - xi)
    c = d / 2.0
    a = (-latus + math.sqrt(latus * latus + 16 * c * c)) / 4.0   # 2 b^2 / a = 4p, b^2 = c^2 - a^2
    b = math.sqrt(c * c - a * a)
    assert abs(2 * b * b / a - latus) < 1e-12
    # The pinhole's ray (r, y) = (u t, u - d) meets the sheet ((y + c) / a)^2 - (r / b)^2 = 1
    # (c = d / 2) where (1/a^2 - t^2/b^2) u^2 - 2 c u / a^2 + c^2 / a^2 - 1 = 0, at the root
    # on the sheet near F1 (y > -c).
    t = rim_px / f
    qa, qb, qc = 1 / a**2 - t**2 / b**2, -2 * c / a**2, c**2 / a**2 - 1
    u = (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    assert u - d > -c
    y_rim, r_rim = u - d, u * t

    def pov(W, H, form="poly"):
        surface = samples.conic(form, -1 / b**2, 1 / a**2, -1 / b**2, 2 * c / a**2, c**2 / a**2 - 1, wrap=True)
        return f"""
#declare Mirror = {surface}
  clipped_by {{ cylinder {{ <0, {-c:.10g}, 0>, <0, {y_rim:.10g}, 0>, {r_rim:.10g} }} }}
  pigment {{ rgb 0 }} finish {{ ambient 0 diffuse 0 specular 0 reflection {{ 1 }} }}
}}
camera {{ perspective location <0, {-d:.10g}, 0> direction <0, {f:.10g}, 0>
          right <{W}, 0, 0> up <0, 0, {-H}> }}
"""

    def ray_radius(y):   # radius of the rim pixel's camera ray at height y
        return (y + d) * t

    return dict(kind="hyperbolic", xi=xi, psi=psi, gamma=gamma, rim=rim_px, pov=pov,
                y_rim=y_rim, r_rim=r_rim, camera_y=-d, ray_radius=ray_radius,
                geometry=dict(focal_distance_m=d, latus_rectum_m=latus, pinhole_focal_px=f, rim_px=rim_px),
                note=f"hyperboloid d = {d:g} m, 4p = {latus:.6g} m, pinhole f = {f:g} px at its outer focus")


def parabolic(latus, s, rim_px):
    """A paraboloid of latus rectum 4p = latus [m] (focus at F1) seen by an
    orthographic camera of s px/m; its edge at radius rim_px / s.
    The same construction as render.parabolic_mirror()."""
    p = latus / 4.0
    gamma = 2 * p * s
    r_rim = rim_px / s
    y_rim = r_rim**2 / (4 * p) - p

    def pov(W, H, form="poly"):
        surface = samples.conic(form, 1 / (4 * p), 0, 1 / (4 * p), -1, -p)
        return f"""
#declare Mirror = {surface}
  clipped_by {{ cylinder {{ <0, {-p - 1e-6:.10g}, 0>, <0, {y_rim:.10g}, 0>, {r_rim:.10g} }} }}
  pigment {{ rgb 0 }} finish {{ ambient 0 diffuse 0 specular 0 reflection {{ 1 }} }}
}}
camera {{ orthographic location <0, -0.11, 0> direction <0, 0.001, 0>
          right <{W / s:.10g}, 0, 0> up <0, 0, {-H / s:.10g}> }}
"""

    return dict(kind="parabolic", xi=1.0, psi=1.0, gamma=gamma, rim=rim_px, pov=pov,
                y_rim=y_rim, r_rim=r_rim, camera_y=-0.11, ray_radius=lambda y: r_rim,
                geometry=dict(latus_rectum_m=latus, orthographic_px_per_m=s, rim_px=rim_px),
                note=f"paraboloid 4p = {latus:g} m, orthographic camera {s:g} px/m")


# The mirrors of render.py, and new ones.
H_SAMPLE = dict(d=0.10, latus=0.32 / 3.0, f=420.0, rim_px=287.0)
P_SAMPLE = dict(latus=0.05, s=10000.0, rim_px=285.0)


def check_mirrors_match_samples():
    """The generalised mirrors reproduce render.py's exactly (render.py keeps
    its hyperbolic mirror a quadric, see render.conic)."""
    h, p = hyperbolic(**H_SAMPLE), parabolic(**P_SAMPLE)
    for mine, form, theirs in ((h, "quadric", samples.hyperbolic_mirror()), (p, "poly", samples.parabolic_mirror())):
        if mine["pov"](samples.W, samples.H, form) != theirs["pov"] or mine["gamma"] != theirs["gamma"] \
                or mine["xi"] != theirs["xi"]:
            raise SystemExit(f"render_sets.py: the {mine['kind']} mirror no longer matches render.py's")


def mirror_elevation_deg(m):
    """Elevation above the horizon seen at the rim: rim = gamma cos e / (xi - sin e)."""
    lo, hi = -1.5, 1.5
    for _ in range(200):
        e = 0.5 * (lo + hi)
        den = m["xi"] - math.sin(e)
        if den > 0 and m["gamma"] * math.cos(e) / den < m["rim"]:
            lo = e
        else:
            hi = e
    return math.degrees(lo)


def mount_ring(m):
    """The black mount that holds the mirror's edge: a flat annulus just above
    the rim, inside the cone of F1's rays through the rim (so it hides no
    reflected ray), whose hole fits the camera's ray through the rim pixel.
    Returns (POV-Ray disc, height, outer radius)."""
    k_rim = m["y_rim"] / m["r_rim"]
    for lift in (0.002, 0.004, 0.006, 0.008, 0.01, 0.015, 0.02, 0.03):
        y = m["y_rim"] + lift
        r_out = 1.35 * m["r_rim"]
        if k_rim > 0:
            r_out = min(r_out, 0.98 * y / k_rim)
        r_hole = m["ray_radius"](y)
        if r_out > r_hole + max(0.003, min(0.006, 0.2 * m["r_rim"])):
            break
    else:
        raise SystemExit(f"render_sets.py: no room for the mirror's mount ({m['note']})")
    return f"disc {{ <0, {y:.10g}, 0>, y, {r_out:.10g}, {r_hole:.10g} }}", y, r_out


# --- materials (POV-Ray strings) -------------------------------------------

def rgb(c):
    if isinstance(c, (int, float)):
        c = [c, c, c]
    return f"rgb <{c[0]:.4g}, {c[1]:.4g}, {c[2]:.4g}>"


def mul(c, k):
    return [min(1.0, v * k) for v in c]


# Pattern functions shared by the colour renders: 1 on the grout (or joint)
# lines of a square grid of pitch S and line width G, 0 elsewhere; planks of
# width W and length L, joints staggered from row to row, G wide.
POV_FUNCTIONS = """
#declare F_Grid = function(x, y, z, S, G) {
  select(min(abs(x - S * floor(x / S + 0.5)), abs(z - S * floor(z / S + 0.5))) - G / 2, 1, 0) }
#declare F_Row = function(x, W) { floor(x / W) }
#declare F_Along = function(x, z, W, L) { z / L + 0.37 * F_Row(x, W) }
#declare F_Plank = function(x, y, z, W, L, G) {
  select(min(abs(x - W * floor(x / W + 0.5)),
             L * abs(F_Along(x, z, W, L) - floor(F_Along(x, z, W, L) + 0.5))) - G / 2,
         0.999,
         0.9 * ((0.618 * F_Row(x, W) + 0.291 * floor(F_Along(x, z, W, L)))
                - floor(0.618 * F_Row(x, W) + 0.291 * floor(F_Along(x, z, W, L))))) }
"""


def texture(pigment, normal=None, finish="F_Matte"):
    n = f" normal {{ {normal} }}" if normal else ""
    return f"texture {{ {pigment}{n} finish {{ {finish} }} }}"


def matte(c, normal=None, finish="F_Matte"):
    return texture(f"pigment {{ {rgb(c)} }}", normal, finish)


def speckled(c, contrast=0.12, scale=0.05, normal=None, finish="F_Matte"):
    """A paint or plaster with a little low-frequency unevenness."""
    return texture(f"pigment {{ bozo scale {scale * 10:g} color_map {{ [0 {rgb(mul(c, 1 - contrast))}] "
                   f"[1 {rgb(mul(c, 1 + contrast))}] }} }}", normal, finish)


def tiles(size, grout, face0, face1, grout_colour, normal="granite 0.05 scale 0.04", finish="F_Matte"):
    """Square tiles of `size` m with `grout` m wide joints; each tile's face
    is a blend of the pigment bodies face0 and face1 chosen per tile."""
    pig = (f"pigment {{ function {{ F_Grid(x, y, z, {size:g}, {grout:g}) }} pigment_map {{ "
           f"[0.5 cells pigment_map {{ [0 {face0}] [1 {face1}] }} scale <{size:g}, 1, {size:g}>] "
           f"[0.5 {rgb(grout_colour)}] }} }}")
    return texture(pig, normal, finish)


def planks(width, length, gap, grain0, grain1, gap_colour, normal="wood 0.08 turbulence 0.04 scale <0.02, 0.02, 1>",
           finish="F_Matte"):
    """Wooden planks along z, `width` x `length` m, joints staggered, `gap` wide;
    each plank blends the grain pigments grain0 and grain1."""
    pig = (f"pigment {{ function {{ F_Plank(x, y, z, {width:g}, {length:g}, {gap:g}) }} pigment_map {{ "
           f"[0 {grain0}] [0.9 {grain1}] [0.95 {rgb(gap_colour)}] [1 {rgb(gap_colour)}] }} }}")
    return texture(pig, normal, finish)


def wood(c0, c1, width, length, gap):
    """Planks of colours between c0 and c1 with darker rings, and dark joints."""
    return planks(width, length, gap, grain(c0, mul(c0, 0.84)), grain(c1, mul(c1, 0.84)), mul(c0, 0.22))


def grain(c0, c1, turbulence=0.05, scale=0.015):
    """A wood grain pigment body, rings along z."""
    return (f"wood turbulence {turbulence:g} scale <{scale:g}, {scale:g}, 1> translate <0.3, 0, 0> "
            f"color_map {{ [0 {rgb(c0)}] [0.6 {rgb(c1)}] [1 {rgb(c0)}] }}")


def granite(c0, c1, scale):
    return f"granite scale {scale:g} color_map {{ [0 {rgb(c0)}] [1 {rgb(c1)}] }}"


def marble(c0, c1, scale=0.3, turbulence=0.8):
    return (f"marble turbulence {turbulence:g} scale {scale:g} rotate <0, 30, 0> "
            f"color_map {{ [0 {rgb(c0)}] [0.8 {rgb(c0)}] [1 {rgb(c1)}] }}")


def carpet(c0, c1, tile=0.5, pile=0.004, finish="F_Matte"):
    """Carpet tiles of `tile` m laid quarter-turned: two slightly different
    pile textures in a checker, each a fine speckle with bumps."""
    def one(a, b):
        return (f"texture {{ pigment {{ granite scale {pile * 4:g} color_map {{ [0 {rgb(a)}] [1 {rgb(b)}] }} }} "
                f"normal {{ bumps 0.9 scale {pile:g} }} finish {{ {finish} }} }}")
    return (f"texture {{ checker {one(c0, c1)} {one(mul(c0, 0.93), mul(c1, 0.95))} "
            f"scale {tile:g} translate <0, 0.001, 0> }}")


def asphalt(c, finish="F_Matte"):
    a = granite(mul(c, 0.7), mul(c, 1.3), 0.02)
    b = granite(mul(c, 0.62), mul(c, 1.1), 0.02)
    return texture(f"pigment {{ bozo scale 1.6 pigment_map {{ [0.25 {a}] [0.75 {b}] }} }}",
                   "granite 0.35 scale 0.008", finish)


def paint(c=(0.86, 0.86, 0.82), finish="F_Matte"):
    return texture(f"pigment {{ {granite(mul(c, 0.88), c, 0.03)} }}", None, finish)


def lawn(c, dry=None, finish="F_Matte"):
    dry = dry or mul(c, 1.2)
    g0 = granite(mul(c, 0.6), mul(c, 1.25), 0.015)
    g1 = granite(mul(dry, 0.7), mul(dry, 1.2), 0.015)
    return texture(f"pigment {{ bozo scale 1.2 pigment_map {{ [0.3 {g0}] [0.8 {g1}] }} }}",
                   "bumps 0.9 scale 0.006", finish)


def concrete(c, finish="F_Matte"):
    return texture(f"pigment {{ bozo scale 0.8 pigment_map {{ [0 {granite(mul(c, 0.85), mul(c, 1.05), 0.03)}] "
                   f"[1 {granite(mul(c, 0.95), mul(c, 1.15), 0.03)}] }} }}", "granite 0.15 scale 0.01", finish)


HEDGE = texture("pigment { granite scale 0.15 color_map { [0 rgb <0.03, 0.09, 0.03>] [1 rgb <0.08, 0.18, 0.05>] } }",
                "bumps 0.9 scale 0.08")
BARK = matte([0.16, 0.11, 0.07], "bumps 0.5 scale 0.05")
LEAVES = texture("pigment { granite scale 0.3 color_map { [0 rgb <0.04, 0.12, 0.03>] [1 rgb <0.12, 0.25, 0.06>] } }",
                 "bumps 0.8 scale 0.2")
GLOW = "texture { pigment { rgb 1 } finish { ambient 1.5 diffuse 0 } } no_shadow"
GLOSS = "F_Matte specular 0.6 roughness 0.003 reflection { 0.12, 0.6 fresnel on } conserve_energy"
CHROME = "ambient 0.05 diffuse 0.15 specular 0.8 roughness 0.001 reflection { 0.7 metallic } metallic"


def glossy(tex):
    """A texture with GLOSS in its finish needs an interior for Fresnel."""
    return tex + " interior { ior 1.5 }"


# --- scenes ----------------------------------------------------------------

FLAT = "finish { ambient 1 diffuse 0 specular 0 }"
# The floor coordinates as colours, for the check that the calibration lifts
# each pixel to the floor point its ray meets: red = x / P, green = z / P,
# both modulo 1 (P = COORDS_PERIOD m), rendered to a linear 16-bit PNG.
COORDS_PERIOD = 1.0
POV_COORDS = f"""
#declare P_Coords = pigment {{ average pigment_map {{
  [1 function {{ x / {COORDS_PERIOD:g} - floor(x / {COORDS_PERIOD:g}) }} color_map {{ [0 rgb 0] [1 rgb <2, 0, 0>] }}]
  [1 function {{ z / {COORDS_PERIOD:g} - floor(z / {COORDS_PERIOD:g}) }} color_map {{ [0 rgb 0] [1 rgb <0, 2, 0>] }}] }} }}
"""


class Part:
    """One POV-Ray object: a union of (geometry, material) pieces, a transform
    applied to all of them, and its role: 'free' floor, the robot's 'body',
    or 'other' (obstacles, walls, background)."""

    def __init__(self, pieces, role, transform=""):
        self.pieces, self.role, self.transform = pieces, role, transform

    def pov(self, mode):
        if mode == "colour":
            inner = " ".join(g[:-1] + f" {m} }}" for g, m in self.pieces)
            return f"union {{ {inner} {self.transform} }}" if len(self.pieces) > 1 or self.transform else inner
        inner = " ".join(g for g, _ in self.pieces)
        if mode == "coords":
            pigment = "P_Coords" if self.role == "free" else "rgb 0"
        else:
            pigment = f"rgb {1 if self.role == ('free' if mode == 'label' else 'body') else 0}"
        return f"union {{ {inner} {self.transform} pigment {{ {pigment} }} {FLAT} }}"


class Scene:
    def __init__(self, name, subset, title, mirror, h, size=(800, 600), outdoor=False):
        self.name, self.set, self.title, self.mirror, self.h = name, subset, title, mirror, h
        self.W, self.H = size
        self.render_size = size     # the frame POV-Ray renders; larger when cropped
        self.crop = None            # (x0, y0): the window's top-left corner in the rendered frame
        self.outdoor = outdoor
        self.parts = []
        self.free_rects = []        # free floor [x0, z0, x1, z1]
        self.footprints, self.body_footprints = [], []
        self.start = self.goal = None
        self.probes = []            # (POV point, label value, body value or None)
        self.lights = []
        self.sky = "background { rgb <0.2, 0.2, 0.2> }"
        self.ambient, self.diffuse, self.ambient_light = 0.2, 0.8, [1, 1, 1]
        self.covers = []
        self.post = {}              # vignetting, grey, noise, jpeg (see postprocess)
        self.has_body = False
        self.proud = 0.0            # the highest paint or rug above the floor plane [m]
        self.splits_floor = False
        self.centre = None          # (radius, depth below F1) of the body's edge that makes the blind spot

    # geometry helpers; heights in metres above the floor, y0 = -h
    @property
    def y0(self):
        return -self.h

    def add(self, pieces, role="other", transform=""):
        if isinstance(pieces, tuple):
            pieces = [pieces]
        self.parts.append(Part(pieces, role, transform))

    def floor(self, x0, z0, x1, z1, tex):
        """Drivable floor: a slab whose top is the floor plane."""
        self.free_rects.append([x0, z0, x1, z1])
        self.add((f"box {{ <{x0:g}, {self.y0 - 0.01:g}, {z0:g}>, <{x1:g}, {self.y0:g}, {z1:g}> }}", tex), "free")

    def marking(self, x0, z0, x1, z1, tex, height=0.0005):
        """Paint (or a rug) on the floor, drivable: `height` proud of it, inside
        a free rectangle."""
        self.proud = max(self.proud, height)
        self.add((f"box {{ <{x0:g}, {self.y0 - 0.005:g}, {z0:g}>, <{x1:g}, {self.y0 + height:g}, {z1:g}> }}", tex),
                 "free")

    def ground(self, tex, depth=0.002):
        """The ground around the free floor (lawn, lower floor): not free."""
        self.add((f"plane {{ y, {self.y0 - depth:g} }}", tex))

    def block(self, x0, z0, x1, z1, height, tex, role="other", base=0.0):
        """A box standing on the floor (base 0) or raised above it."""
        if base <= 0.0:
            (self.body_footprints if role == "body" else self.footprints).append(["box", x0, z0, x1, z1])
        bottom = self.y0 - 0.01 if base <= 0.0 else self.y0 + base
        self.add((f"box {{ <{x0:g}, {bottom:g}, {z0:g}>, <{x1:g}, {self.y0 + height:g}, {z1:g}> }}", tex), role)

    def cyl(self, x, z, r, height, tex, role="other", base=0.0):
        if base <= 0.0:
            (self.body_footprints if role == "body" else self.footprints).append(["disc", x, z, r])
        bottom = self.y0 - 0.01 if base <= 0.0 else self.y0 + base
        self.add((f"cylinder {{ <{x:g}, {bottom:g}, {z:g}>, <{x:g}, {self.y0 + height:g}, {z:g}>, {r:g} }}", tex), role)

    def wall(self, x0, z0, x1, z1, height, tex):
        self.block(x0, z0, x1, z1, height, tex)

    def probe_floor(self, x, z, label=255, body=None):
        self.probes.append(((x, self.y0, z), label, body))

    def probe(self, x, height, z, label=0, body=None):
        self.probes.append(((x, self.y0 + height, z), label, body))

    # composite objects ---------------------------------------------------
    def person(self, x, z, heading, shirt, trousers, skin=(0.75, 0.55, 0.42), hair=(0.12, 0.08, 0.05)):
        """A person standing on the floor: legs together (no floor between
        them), feet, torso, arms, head, turned by `heading` degrees (the
        feet point along (sin, cos) of it in x, z)."""
        y = self.y0
        ch, sh = math.cos(math.radians(heading)), math.sin(math.radians(heading))

        def rot(px, pz):   # the person's frame (x across, z forward) to the scene's
            return x + ch * px + sh * pz, z - sh * px + ch * pz
        pieces = []
        for s in (-1, 1):
            pieces.append((f"cylinder {{ <{s * 0.075:g}, {y - 0.01:g}, 0>, <{s * 0.075:g}, {y + 0.86:g}, 0>, 0.075 }}",
                           matte(trousers)))
            pieces.append((f"box {{ <{s * 0.075 - 0.05:g}, {y - 0.01:g}, -0.06>, <{s * 0.075 + 0.05:g}, {y + 0.07:g}, 0.18> }}",
                           matte([0.1, 0.09, 0.08])))
            pieces.append((f"cylinder {{ <{s * 0.2:g}, {y + 1.40:g}, 0>, <{s * 0.25:g}, {y + 0.82:g}, 0.05>, 0.045 }}",
                           matte(shirt)))
            pieces.append((f"sphere {{ <{s * 0.25:g}, {y + 0.80:g}, 0.05>, 0.05 }}", matte(skin)))
            cx, cz = rot(s * 0.075, 0.0)
            self.footprints.append(["disc", round(cx, 5), round(cz, 5), 0.075])
            self.footprints.append(["poly", [[round(v, 5) for v in rot(s * 0.075 + dx, dz)]
                                             for dx, dz in ((-0.05, -0.06), (0.05, -0.06), (0.05, 0.18), (-0.05, 0.18))]])
        pieces.append((f"sphere {{ 0, 1 scale <0.21, 0.34, 0.13> translate <0, {y + 1.14:g}, 0> }}", matte(shirt)))
        pieces.append((f"cylinder {{ <0, {y + 1.40:g}, 0>, <0, {y + 1.55:g}, 0>, 0.05 }}", matte(skin)))
        pieces.append((f"sphere {{ <0, {y + 1.64:g}, 0>, 0.105 }}", matte(skin)))
        pieces.append((f"sphere {{ <0, {y + 1.67:g}, -0.01>, 0.107 }}", matte(hair)))
        # POV-Ray's matrix maps (x, y, z) to (m00 x + m10 y + m20 z + m30, ...).
        self.add(pieces, "other", f"matrix <{ch:.9f}, 0, {-sh:.9f}, 0, 1, 0, {sh:.9f}, 0, {ch:.9f}, {x:g}, 0, {z:g}>")

    def pole(self, x, z, r, height, tex, base_r=0.0, base_tex=None, top=None):
        """A thin pole (stanchion, post, lamp) with an optional round base."""
        y = self.y0
        pieces = [(f"cylinder {{ <{x:g}, {y - 0.01:g}, {z:g}>, <{x:g}, {y + height:g}, {z:g}>, {r:g} }}", tex)]
        if base_r > 0:
            pieces.append((f"cylinder {{ <{x:g}, {y - 0.01:g}, {z:g}>, <{x:g}, {y + 0.03:g}, {z:g}>, {base_r:g} }}",
                           base_tex or tex))
        if top:
            pieces.append((f"sphere {{ <{x:g}, {y + height:g}, {z:g}>, {top[0]:g} }}", top[1]))
        self.footprints.append(["disc", x, z, max(r, base_r)])
        self.add(pieces)

    def tree(self, x, z, trunk_r, height, crown_r, bark=BARK, leaves=LEAVES):
        """A trunk and a crown above the viewpoint (it hides no floor)."""
        y = self.y0
        self.footprints.append(["disc", x, z, trunk_r])
        self.add([(f"cylinder {{ <{x:g}, {y - 0.01:g}, {z:g}>, <{x:g}, {y + height:g}, {z:g}>, {trunk_r:g} }}", bark),
                  (f"sphere {{ 0, 1 scale <{crown_r:g}, {0.8 * crown_r:g}, {crown_r:g}> "
                   f"translate <{x:g}, {y + height + 0.5 * crown_r:g}, {z:g}> }}", leaves)])

    def vehicle(self, x0, z0, x1, z1, height, body_tex, glass=(0.05, 0.06, 0.08)):
        """A parked car or van along z: a body to the ground (nothing to see
        under it), a cabin with dark windows, wheels."""
        y = self.y0
        self.footprints.append(["box", x0, z0, x1, z1])
        lo, L = 0.55 * height, z1 - z0
        cz0, cz1 = z0 + 0.25 * L, z1 - 0.12 * L
        pieces = [(f"box {{ <{x0:g}, {y - 0.01:g}, {z0:g}>, <{x1:g}, {y + lo:g}, {z1:g}> }}", body_tex),
                  (f"box {{ <{x0 + 0.06:g}, {y + lo - 0.01:g}, {cz0:g}>, <{x1 - 0.06:g}, {y + height:g}, {cz1:g}> }}",
                   body_tex),
                  (f"box {{ <{x0 + 0.055:g}, {y + lo + 0.06:g}, {cz0 + 0.08:g}>, <{x1 - 0.055:g}, "
                   f"{y + height - 0.06:g}, {cz1 - 0.08:g}> }}", matte(glass, finish="F_Matte specular 0.5"))]
        for wz in (z0 + 0.17 * L, z1 - 0.17 * L):
            pieces.append((f"cylinder {{ <{x0 - 0.01:g}, {y + 0.3:g}, {wz:g}>, <{x1 + 0.01:g}, {y + 0.3:g}, {wz:g}>, 0.3 }}",
                           matte(0.06)))
        self.add(pieces)

    # the robot -------------------------------------------------------------
    def mast(self, colour=(0.15, 0.15, 0.17)):
        """The plain mast of render.py: the blind spot of a scene without a body."""
        top = min(samples.BODY_TOP, self.mirror["camera_y"] - 0.02)
        self.centre = (samples.BODY_RADIUS, -top)
        self.add((f"cylinder {{ <0, {self.y0 - 0.01:g}, 0>, <0, {top:g}, 0>, {samples.BODY_RADIUS:g} }}",
                  matte(colour, finish="ambient 0.3 diffuse 0.7")))
        self.body_footprints.append(["disc", 0, 0, samples.BODY_RADIUS])

    def camera_head(self, housing_r=0.032, housing_len=0.10, mast_r=0.018, mast_bottom=None,
                    struts=3, strut_r=0.0025, strut_angle=90.0, colour=(0.08, 0.08, 0.09)):
        """The camera's own body: the lens housing just below the lens (its
        edge makes the blind spot), a mast down to `mast_bottom` (height above
        the floor), and thin struts holding the mirror's mount: each a radial
        arm out from the housing below the lens and a vertical rod outside
        the camera's view of the mirror, up to the mount."""
        m = self.mirror
        top = m["camera_y"] - 0.004
        self.centre = (housing_r, -top)
        tex = matte(colour, finish="F_Matte specular 0.3 roughness 0.02")
        pieces = [(f"cylinder {{ <0, {top - housing_len:g}, 0>, <0, {top:g}, 0>, {housing_r:g} }}", tex)]
        if mast_bottom is not None:
            pieces.append((f"cylinder {{ <0, {self.y0 + mast_bottom:g}, 0>, <0, {top - housing_len + 0.001:g}, 0>, "
                           f"{mast_r:g} }}", tex))
        _, ry, r_out = mount_ring(m)
        strut_r = min(strut_r, 0.035 * m["r_rim"], (r_out - m["ray_radius"](ry) - 0.0016) / 2)
        rs = r_out - strut_r - 0.001
        if not rs - strut_r > m["ray_radius"](ry) + 0.0005:
            raise SystemExit(f"render_sets.py: the struts of {self.name} would hide the mirror")
        arm_y = top - 0.03
        steel = matte([0.6, 0.6, 0.62], finish="F_Matte specular 0.6 roughness 0.01")
        for k in range(struts):
            a = math.radians(strut_angle + 360.0 * k / struts)
            x1, z1 = rs * math.cos(a), rs * math.sin(a)
            pieces.append((f"cylinder {{ <0, {arm_y:g}, 0>, <{x1:.6f}, {arm_y:g}, {z1:.6f}>, {strut_r:g} }}", steel))
            pieces.append((f"sphere {{ <{x1:.6f}, {arm_y:g}, {z1:.6f}>, {strut_r:g} }}", steel))
            pieces.append((f"cylinder {{ <{x1:.6f}, {arm_y:g}, {z1:.6f}>, <{x1:.6f}, {ry:.6f}, {z1:.6f}>, {strut_r:g} }}",
                           steel))
        self.add(pieces, "body")
        self.has_body = True

    def wheels(self, xs, zs, r, grey=0.03):
        """Wheels on axles along x: one for each (x0, x1) span in xs and centre z in zs."""
        for x0, x1 in xs:
            for z in zs:
                self.body_footprints.append(["box", x0, z - r, x1, z + r])
                self.add((f"cylinder {{ <{x0:g}, {self.y0 + r:g}, {z:g}>, <{x1:g}, {self.y0 + r:g}, {z:g}>, {r:g} }}",
                          matte(grey)), "body")

    def cable(self, pts, r, colour):
        """A cable of the robot through the POV-Ray points pts (a cubic spline;
        the first and last points are its control points)."""
        body = ", ".join(f"<{x:g}, {y:g}, {z:g}>, {r:g}" for x, y, z in pts)
        self.add((f"sphere_sweep {{ cubic_spline {len(pts)}, {body} }}", matte(colour, finish="F_Matte specular 0.4")), "body")

    # rendering -----------------------------------------------------------
    def pov(self, mode):
        """mode: 'colour', 'label' (free floor white), 'body' (the body white)
        or 'coords' (the free floor coloured by its coordinates)."""
        W, H = self.render_size
        out = [f"// Generated by render_sets.py: {self.title}",
               f"// Render at {W}x{H}" + (f", then crop the {self.W}x{self.H} window at ({self.crop[0]}, {self.crop[1]})"
                                          if self.crop else "") + ".",
               "#version 3.7;"]
        if mode == "colour":
            out.append(f"global_settings {{ assumed_gamma 1.0 ambient_light {rgb(self.ambient_light)} max_trace_level 10 }}")
            out.append(POV_FUNCTIONS)
            out.append(f"#declare F_Matte = finish {{ ambient {self.ambient:g} diffuse {self.diffuse:g} }}")
        else:
            out.append("global_settings { assumed_gamma 1.0 ambient_light rgb 1 max_trace_level 10 }")
            if mode == "coords":
                out.append(POV_COORDS)
        out.append(self.mirror["pov"](W, H))
        out.append("object { Mirror }")
        ring = mount_ring(self.mirror)[0]
        if mode == "colour":
            out.append(self.sky)
            out.extend(self.lights)
            out.append(ring[:-1] + " pigment { rgb 0.02 } finish { ambient 0.1 diffuse 0.3 } }")
        else:
            out.append("background { rgb 0 }")
            white = mode == "body" and self.has_body
            out.append(ring[:-1] + f" pigment {{ rgb {1 if white else 0} }} {FLAT} }}")
        for p in self.parts:
            out.append(p.pov(mode))
        return "\n".join(out) + "\n"


# --- calibration, description, post-processing ------------------------------

def blind_radius(s):
    """Image radius of the edge of the robot's centre (mast or lens housing), plus 3 px."""
    x, z = s.centre
    n = math.hypot(x, z)
    return s.mirror["gamma"] * (x / n) / (z / n + s.mirror["xi"]) + 3.0


def principal_point(s):
    W, H = s.render_size
    if s.crop and not (0 <= s.crop[0] and s.crop[0] + s.W <= W and 0 <= s.crop[1] and s.crop[1] + s.H <= H):
        raise SystemExit(f"render_sets.py: {s.name}: the crop window leaves the rendered frame")
    cx, cy = (W - 1) / 2.0, (H - 1) / 2.0
    if s.crop:
        cx, cy = cx - s.crop[0], cy - s.crop[1]
    return cx, cy


def calibration(s, full_frame=False):
    """The calibration as a dict; full_frame: of the rendered frame before a crop."""
    cx, cy = principal_point(s)
    W, H = s.W, s.H
    if full_frame and s.crop:
        cx, cy = cx + s.crop[0], cy + s.crop[1]
        W, H = s.render_size
    return dict(W=W, H=H, xi=s.mirror["xi"], fx=s.mirror["gamma"], fy=s.mirror["gamma"], cx=cx, cy=cy,
                blind=blind_radius(s), rim=s.mirror["rim"], h=s.h)


def image_name(s):
    return s.name + (".jpg" if "jpeg" in s.post else ".png")


def calibration_yaml(s):
    c = calibration(s)
    m = s.mirror
    lines = ["%YAML:1.0", "---", f"# {s.title}; {m['note']}.",
             f"# Derived from the mirror geometry by render_sets.py; the viewpoint is {s.h:g} m above the floor."]
    if s.crop:
        W, H = s.render_size
        lines.append(f"# Rendered at {W}x{H} (principal point ({(W - 1) / 2:g}, {(H - 1) / 2:g})) and cropped to the "
                     f"{s.W}x{s.H} window at ({s.crop[0]}, {s.crop[1]}):")
        lines.append(f"# cx = {(W - 1) / 2:g} - {s.crop[0]}, cy = {(H - 1) / 2:g} - {s.crop[1]}; "
                     "the mirror circle is cut by the frame.")
    lines += ["model: unified", f"mirror: {m['kind']}", f"image_width: {s.W}", f"image_height: {s.H}",
              f"xi: {c['xi']:.17g}", f"fx: {c['fx']:.17g}", f"fy: {c['fy']:.17g}", f"cx: {c['cx']}", f"cy: {c['cy']}",
              "skew: 0.", "distortion: [ 0., 0., 0., 0. ]", f"blind_radius: {c['blind']:.6g}",
              f"rim_radius: {c['rim']}", f"floor_height: {s.h:g}"]
    if s.has_body:
        lines.append(f"body_mask: {s.name}_body.png")
    return "\n".join(lines) + "\n"


VIGNETTING_LAW = "I * (1 + (r / R)^2)^-2 (the cos^4 law), r = distance from the principal point [px]"
GREY_WEIGHTS = [0.299, 0.587, 0.114]


def postprocess_description(s):
    d = {}
    order = []
    if s.crop:
        W, H = s.render_size
        d["crop"] = dict(render_size=[W, H], window=[s.crop[0], s.crop[1], s.W, s.H],
                         note="the principal point moves by minus the window's corner")
        order.append("crop")
    if "vignetting" in s.post:
        R = s.post["vignetting"]
        d["vignetting"] = dict(law=VIGNETTING_LAW, R_px=R, factor_at_rim=round((1 + (s.mirror["rim"] / R) ** 2) ** -2, 4))
        order.append("vignetting")
    if s.post.get("grey"):
        d["grey"] = dict(weights_rgb=GREY_WEIGHTS, note="a single-channel camera")
        order.append("grey")
    if "noise" in s.post:
        sigma, seed = s.post["noise"]
        d["noise"] = dict(sigma=sigma, seed=seed, generator="numpy.random.RandomState(seed).normal(0, sigma), "
                          "added in 8-bit units before rounding")
        order.append("noise")
    if "jpeg" in s.post:
        d["jpeg"] = dict(quality=s.post["jpeg"], encoder="OpenCV imwrite")
        order.append("jpeg")
    d["order"] = order
    return d


def covers(s):
    c = list(s.covers)
    c.append(s.mirror["kind"])
    g = s.mirror["geometry"]
    sample = H_SAMPLE if s.mirror["kind"] == "hyperbolic" else P_SAMPLE
    if any(abs(g[k] - v) > 1e-12 for k, v in zip(list(g), sample.values())):
        c.append("new_mirror")
    c.append(f"size_{s.W}x{s.H}")
    if s.has_body:
        c.append("robot_body")
    if s.splits_floor:
        c.append("body_splits_floor")
    c += [k for k in ("crop", "vignetting", "grey", "noise", "jpeg") if k in postprocess_description(s)]
    return [{"crop": "crop_off_centre", "grey": "grey_camera"}.get(k, k) for k in c]


def description(s):
    d = dict(name=s.name, title=s.title, set=s.set, covers=covers(s),
             mirror=dict(kind=s.mirror["kind"], xi=s.mirror["xi"], gamma=s.mirror["gamma"], note=s.mirror["note"],
                         **s.mirror["geometry"]),
             outdoor=s.outdoor, floor_height=s.h, size=[s.W, s.H],
             image=image_name(s), label=s.name + "_label.png", calibration=s.name + ".yaml")
    if s.has_body:
        d["body"] = s.name + "_body.png"
    d.update(frame="sphere frame: x = image columns, y = image rows, z down [m]",
             free_rectangles=s.free_rects,
             obstacle_footprints=s.footprints, body_footprints=s.body_footprints,
             start=s.start, goal=s.goal, splits_floor=s.splits_floor,
             postprocess=postprocess_description(s))
    return d


def postprocess(s, raw):
    """The frame the camera delivers, from POV-Ray's colour render (BGR)."""
    img = raw
    if s.crop:
        x0, y0 = s.crop
        img = img[y0:y0 + s.H, x0:x0 + s.W]
    f = img.astype(np.float64)
    if "vignetting" in s.post:
        cx, cy = principal_point(s)
        yy, xx = np.mgrid[0:s.H, 0:s.W]
        r2 = ((xx - cx) ** 2 + (yy - cy) ** 2) / float(s.post["vignetting"]) ** 2
        f = f * ((1 + r2) ** -2)[..., None]
    if s.post.get("grey"):
        f = f[..., 2] * GREY_WEIGHTS[0] + f[..., 1] * GREY_WEIGHTS[1] + f[..., 0] * GREY_WEIGHTS[2]
    if "noise" in s.post:
        sigma, seed = s.post["noise"]
        f = f + np.random.RandomState(seed).normal(0.0, sigma, f.shape)
    return np.clip(np.rint(f), 0, 255).astype(np.uint8)


def flat_mask(raw, what):
    """A flat render as a 0/255 single-channel mask; anything else is an error."""
    if raw.ndim == 3:
        if not (np.array_equal(raw[..., 0], raw[..., 1]) and np.array_equal(raw[..., 0], raw[..., 2])):
            raise SystemExit(f"render_sets.py: {what}: the flat render is not grey")
        raw = raw[..., 0]
    values = set(np.unique(raw).tolist())
    if not values <= {0, 255}:
        raise SystemExit(f"render_sets.py: {what}: values {sorted(values)} besides 0 and 255")
    return raw.copy()


# --- checks ----------------------------------------------------------------

def project(c, P):
    """Pixel of the POV-Ray point P = (x, y, z) with the calibration's formulas
    (sphere frame (x, z, -y); docs/algorithm.md section 1)."""
    X = np.array([P[0], P[2], -P[1]], dtype=np.float64)
    sx, sy, sz = X / np.linalg.norm(X)
    return c["fx"] * sx / (sz + c["xi"]) + c["cx"], c["fy"] * sy / (sz + c["xi"]) + c["cy"]


def lift_to_floor(c, u, v):
    """Floor points (POV-Ray x, z) of pixels (u, v), and where the ray meets the floor."""
    mx, my = (u - c["cx"]) / c["fx"], (v - c["cy"]) / c["fy"]
    r2 = mx * mx + my * my
    xi = c["xi"]
    a = (xi + np.sqrt(np.maximum(0.0, 1 + (1 - xi * xi) * r2))) / (1 + r2)
    sz = a - xi
    ok = sz > 1e-9
    t = np.where(ok, c["h"] / np.where(ok, sz, 1.0), 0.0)
    return a * mx * t, a * my * t, ok


def inside_polygon(px, pz, poly):
    """Signed distances of points (px, pz) to a polygon: > 0 inside, < 0 outside."""
    cnt = np.array(poly, dtype=np.float64).reshape(-1, 1, 2)
    d = np.array([cv2.pointPolygonTest(cnt.astype(np.float32), (float(x), float(z)), True)
                  for x, z in zip(px, pz)])
    return d


def check_lift(s, c, label, what):
    """Every label pixel, lifted to the floor, is free floor outside every footprint."""
    v, u = np.nonzero(label)
    x, z, ok = lift_to_floor(c, u.astype(np.float64), v.astype(np.float64))
    if not ok.all():
        raise SystemExit(f"{what}: {np.count_nonzero(~ok)} label pixels look above the horizon")
    # POV-Ray's round-off, and paint or a rug `proud` above the floor plane,
    # seen at distance d from the foot of the viewpoint, lifts d proud / h too far.
    d = np.hypot(x, z)
    eps = 1e-4 * np.maximum(1.0, d) + 1.01 * s.proud * d / s.h
    free = np.zeros(len(x), bool)
    for x0, z0, x1, z1 in s.free_rects:
        free |= (x >= x0 - eps) & (x <= x1 + eps) & (z >= z0 - eps) & (z <= z1 + eps)
    if not free.all():
        i = np.flatnonzero(~free)[0]
        raise SystemExit(f"{what}: {np.count_nonzero(~free)} label pixels are not on the free floor, "
                         f"e.g. pixel ({u[i]}, {v[i]}) at floor ({x[i]:.4f}, {z[i]:.4f})")
    blocked = np.zeros(len(x), bool)
    for fp in s.footprints + s.body_footprints:
        if fp[0] == "box":
            _, x0, z0, x1, z1 = fp
            blocked |= (x > x0 + eps) & (x < x1 - eps) & (z > z0 + eps) & (z < z1 - eps)
        elif fp[0] == "disc":
            _, fx, fz, r = fp
            blocked |= np.hypot(x - fx, z - fz) < r - eps
        else:
            near = np.ones(len(x), bool)
            pts = np.array(fp[1])
            near &= (x > pts[:, 0].min() - 0.01) & (x < pts[:, 0].max() + 0.01)
            near &= (z > pts[:, 1].min() - 0.01) & (z < pts[:, 1].max() + 0.01)
            if near.any():
                blocked[near] |= inside_polygon(x[near], z[near], fp[1]) > eps[near]
    if blocked.any():
        i = np.flatnonzero(blocked)[0]
        raise SystemExit(f"{what}: {np.count_nonzero(blocked)} label pixels lie in a footprint, "
                         f"e.g. pixel ({u[i]}, {v[i]}) at floor ({x[i]:.4f}, {z[i]:.4f})")
    r = np.hypot(u - c["cx"], v - c["cy"])
    if r.max() > c["rim"] + 0.5 or r.min() < c["blind"] - 3.0:
        raise SystemExit(f"{what}: label pixels outside blind spot and rim ({r.min():.1f} .. {r.max():.1f} px)")


def floor_coordinates(s):
    """The floor point each pixel's ray meets (POV-Ray x, z), from the coords
    render of the window; NaN off the free floor."""
    raw = crop(s, povray(s, "_coords", False, s.pov("coords"), ("+FN16", "File_Gamma=1.0")))
    if raw.dtype != np.uint16:
        raise SystemExit(f"render_sets.py: {s.name}: the coordinate render is not 16-bit")
    return raw[..., 2] / 65535.0 * COORDS_PERIOD, raw[..., 1] / 65535.0 * COORDS_PERIOD


def check_rays(s, c, label, coords, what):
    """The calibration lifts every label pixel to the floor point its ray met
    in POV-Ray (known modulo COORDS_PERIOD from the coords render)."""
    v, u = np.nonzero(label)
    x, z, _ = lift_to_floor(c, u.astype(np.float64), v.astype(np.float64))
    fx, fz = coords[0][v, u], coords[1][v, u]
    hx = fx + COORDS_PERIOD * np.round((x - fx) / COORDS_PERIOD)
    hz = fz + COORDS_PERIOD * np.round((z - fz) / COORDS_PERIOD)
    d = np.hypot(x, z)
    err = np.hypot(hx - x, hz - z)
    tol = 1e-4 * np.maximum(1.0, d) + 1.01 * s.proud * d / s.h + 2.0 * COORDS_PERIOD / 65535
    if (err > tol).any():
        i = int(np.argmax(err - tol))
        raise SystemExit(f"{what}: {np.count_nonzero(err > tol)} label pixels lift to the wrong floor point, "
                         f"e.g. pixel ({u[i]}, {v[i]}): calibration ({x[i]:.4f}, {z[i]:.4f}), "
                         f"ray ({hx[i]:.4f}, {hz[i]:.4f})")
    return float(err.max())


def pixel(c, P):
    u, v = project(c, P)
    i, j = int(round(u)), int(round(v))
    if not (0 <= i < c["W"] and 0 <= j < c["H"]):
        return None
    return i, j


def check_scene(s, label, body, full_label=None):
    """The self-checks of one rendered scene; returns a short report."""
    what = f"render_sets.py: {s.name}"
    c = calibration(s)
    if body is not None and np.count_nonzero(label & body):
        raise SystemExit(f"{what}: body mask and label overlap on {np.count_nonzero(label & body)} pixels")
    ray_error = check_rays(s, c, label, floor_coordinates(s), what)
    check_lift(s, c, label, what)
    for P, want_label, want_body in s.probes:
        ij = pixel(c, P)
        if ij is None:
            raise SystemExit(f"{what}: probe {P} projects outside the image")
        i, j = ij
        if label[j, i] != want_label:
            raise SystemExit(f"{what}: probe {P} at pixel {ij}: label {label[j, i]}, expected {want_label}")
        if want_body is not None and (body is None or body[j, i] != want_body):
            raise SystemExit(f"{what}: probe {P} at pixel {ij}: body {None if body is None else body[j, i]}, "
                             f"expected {want_body}")
    n, comp = cv2.connectedComponents(label, connectivity=8)
    ends = []
    for name, p in (("start", s.start), ("goal", s.goal)):
        ij = pixel(c, (p[0], -s.h, p[1]))
        if ij is None or label[ij[1], ij[0]] != 255:
            raise SystemExit(f"{what}: the {name} {p} does not project onto a free label pixel ({ij})")
        ends.append(comp[ij[1], ij[0]])
    if ends[0] != ends[1]:
        raise SystemExit(f"{what}: start and goal lie on different free components of the label")
    report = dict(probes=len(s.probes), label_pixels=int(np.count_nonzero(label)),
                  ray_error_mm=round(1000 * ray_error, 3))
    if s.splits_floor:
        # Some floor is cut off from the main free component in the image and
        # joined to it only through the body.
        areas = np.bincount(comp.ravel())
        main = 1 + int(np.argmax(areas[1:]))
        _, joined = cv2.connectedComponents(label | body, connectivity=8)
        cut = [k for k in range(1, n) if k != main and areas[k] >= 200
               and joined[comp == k][0] == joined[comp == main][0]]
        if not cut:
            raise SystemExit(f"{what}: the body does not split the floor")
        report["floor_cut_off_by_body_px"] = int(sum(areas[k] for k in cut))
    if s.crop:
        cf = calibration(s, full_frame=True)
        check_lift(s, cf, full_label, what + " (full frame)")
        x0, y0 = s.crop
        if not np.array_equal(full_label[y0:y0 + s.H, x0:x0 + s.W], label):
            raise SystemExit(f"{what}: the label is not the crop of the full frame's")
        for P, _, _ in s.probes + [((s.start[0], -s.h, s.start[1]), 0, 0)]:
            uf, vf = project(cf, P)
            uc, vc = project(c, P)
            if abs(uf - uc - x0) > 1e-9 or abs(vf - vc - y0) > 1e-9:
                raise SystemExit(f"{what}: the crop moves the principal point inconsistently")
            if full_label[int(round(vf)), int(round(uf))] != label[int(round(vc)), int(round(uc))]:
                raise SystemExit(f"{what}: probe {P} differs between the full frame and the crop")
        cx, cy = c["cx"], c["cy"]
        if not (cx - c["rim"] < 0 or cy - c["rim"] < 0 or cx + c["rim"] > s.W - 1 or cy + c["rim"] > s.H - 1):
            raise SystemExit(f"{what}: the crop does not cut the mirror circle")
        if abs(cx - (s.W - 1) / 2) < 10 and abs(cy - (s.H - 1) / 2) < 10:
            raise SystemExit(f"{what}: the crop leaves the principal point at the centre")
    return report


def domain_mask(c):
    yy, xx = np.mgrid[0:c["H"], 0:c["W"]]
    r = np.hypot(xx - c["cx"], yy - c["cy"])
    return (r > c["blind"]) & (r <= c["rim"])


# --- the scenes ------------------------------------------------------------
# Heights in metres above the floor; x, z on the floor (z = image rows).

def area_light(x, y, z, power, sx, sz, n=6, m=None, fade=None, vertical=False):
    """A rectangular light panel (soft shadows), sx by sz (sx by sz along y
    when vertical), without jitter so renders repeat."""
    m = m or n
    f = f" fade_distance {fade[0]:g} fade_power {fade[1]:g}" if fade else ""
    axes = f"<0, {sx:g}, 0>, <0, 0, {sz:g}>" if vertical else f"<{sx:g}, 0, 0>, <0, 0, {sz:g}>"
    return (f"light_source {{ <{x:g}, {y:g}, {z:g}> {rgb(power)} area_light {axes}, {n}, {m} "
            f"adaptive 1{f} }}")


def point_light(x, y, z, power, fade=None, shadowless=False):
    f = f" fade_distance {fade[0]:g} fade_power {fade[1]:g}" if fade else ""
    return f"light_source {{ <{x:g}, {y:g}, {z:g}> {rgb(power)}{f}{' shadowless' if shadowless else ''} }}"


def sun(azimuth, elevation, power):
    """Parallel sunlight from azimuth (degrees from +x towards +z) and elevation."""
    a, e = math.radians(azimuth), math.radians(elevation)
    d = [math.cos(e) * math.cos(a), math.sin(e), math.cos(e) * math.sin(a)]
    return (f"light_source {{ <{1000 * d[0]:.6g}, {1000 * d[1]:.6g}, {1000 * d[2]:.6g}> {rgb(power)} "
            f"parallel point_at <0, 0, 0> }}")


def outdoors(s, azimuth, elevation, power=(2.0, 1.9, 1.7)):
    """Sky, a sun (hard shadows) and the sky's light from above (the ambient
    and a shadowless fill): a sunlit floor is about four times its shadow."""
    s.sky = SKY
    s.ambient, s.diffuse, s.ambient_light = 0.1, 0.8, [0.85, 0.9, 1.0]
    s.lights = [sun(azimuth, elevation, list(power)), point_light(0, 1000, 0, [0.1, 0.12, 0.16], shadowless=True)]


SKY = ("sky_sphere { pigment { gradient y color_map { [0 rgb <0.86, 0.9, 0.97>] [0.35 rgb <0.45, 0.62, 0.9>] "
       "[1 rgb <0.25, 0.42, 0.8>] } } }")


def room(s, x0, z0, x1, z1, height, tex, t=0.12, doors=()):
    """Four walls around [x0, x1] x [z0, z1], `t` thick, with door gaps:
    doors = [(side, a, b)], side in 'x0', 'x1', 'z0', 'z1', the gap from a to b."""
    spans = {"x0": (z0 - t, z1 + t), "x1": (z0 - t, z1 + t), "z0": (x0, x1), "z1": (x0, x1)}
    for side, (a0, a1) in spans.items():
        cuts = sorted((a, b) for sd, a, b in doors if sd == side)
        pieces, at = [], a0
        for a, b in cuts:
            pieces.append((at, a))
            at = b
        pieces.append((at, a1))
        for a, b in pieces:
            if b - a < 1e-9:
                continue
            if side == "x0":
                s.wall(x0 - t, a, x0, b, height, tex)
            elif side == "x1":
                s.wall(x1, a, x1 + t, b, height, tex)
            elif side == "z0":
                s.wall(a, z0 - t, b, z0, height, tex)
            else:
                s.wall(a, z1, b, z1 + t, height, tex)


def ceiling(s, x0, z0, x1, z1, height, tex):
    s.add((f"box {{ <{x0:g}, {s.y0 + height:g}, {z0:g}>, <{x1:g}, {s.y0 + height + 0.1:g}, {z1:g}> }}", tex))


def glowing_lamps(s, spots, height, r, disc=False):
    """The glowing bulbs (or round fittings, disc) of ceiling lamps at (x, z) spots."""
    y = s.y0 + height
    for x, z in spots:
        shape = (f"cylinder {{ <{x:g}, {y:g}, {z:g}>, <{x:g}, {y + 0.05:g}, {z:g}>, {r:g} }}" if disc
                 else f"sphere {{ <{x:g}, {y:g}, {z:g}>, {r:g} }}")
        s.add((shape, GLOW))


def lamp_panel(s, x, z, height, sx, sz):
    """The glowing face of a ceiling light (seen, and reflected by glossy floors)."""
    s.add((f"box {{ <{x - sx / 2:g}, {s.y0 + height - 0.02:g}, {z - sz / 2:g}>, <{x + sx / 2:g}, {s.y0 + height:g}, "
           f"{z + sz / 2:g}> }}", "texture { pigment { rgb 1 } finish { ambient 1.4 diffuse 0 } } no_shadow"))


def office_doorway_tiles():
    s = Scene("office_doorway_tiles", "tuning",
              "an office with cream tiles and dark grout, walls and a desk of nearly the floor's colour, "
              "soft shadows from ceiling panels, and a doorway into a carpeted room",
              hyperbolic(**H_SAMPLE), 0.7)
    s.ambient, s.diffuse = 0.07, 0.8
    cream0, cream1 = [0.50, 0.45, 0.35], [0.55, 0.50, 0.40]
    s.floor(-3.5, -2.5, 1.5, 3.0, tiles(0.4, 0.008, granite(mul(cream0, 0.94), cream0, 0.04),
                                         granite(mul(cream1, 0.94), cream1, 0.04), [0.10, 0.09, 0.08]))
    s.floor(1.5, -0.5, 1.62, 0.6, matte([0.25, 0.22, 0.18]))
    s.floor(1.62, -2.5, 5.0, 3.0, carpet([0.13, 0.15, 0.19], [0.22, 0.25, 0.30]))
    s.ground(matte(0.1))
    wall = speckled([0.52, 0.47, 0.37], 0.05)
    room(s, -3.5, -2.5, 1.5, 3.0, 2.6, wall, doors=[("x1", -0.5, 0.6)])
    room(s, 1.62, -2.5, 5.0, 3.0, 2.6, speckled([0.42, 0.44, 0.48], 0.05), doors=[("x0", -0.62, 0.72)])
    ceiling(s, -3.7, -2.7, 5.2, 3.2, 2.6, matte(0.6))
    for x, z in ((-2.4, -1.6), (0.3, 2.2), (4.0, -1.4)):
        lamp_panel(s, x, z, 2.6, 1.2, 0.6)
    s.lights = [area_light(-2.4, s.y0 + 2.5, -1.6, 0.6, 1.2, 0.6, 8, 4),
                area_light(0.3, s.y0 + 2.5, 2.2, 0.6, 1.2, 0.6, 8, 4),
                area_light(4.0, s.y0 + 2.5, -1.4, 0.6, 1.2, 0.6, 8, 4)]
    s.mast()
    s.block(-2.6, 1.4, -1.2, 2.2, 0.75, texture(f"pigment {{ {grain([0.52, 0.45, 0.34], [0.46, 0.39, 0.29])} }}"))
    s.block(-0.9, -2.45, 0.1, -2.0, 1.9, speckled([0.45, 0.45, 0.43], 0.03))
    s.block(0.7, 0.9, 1.1, 1.3, 0.35, speckled([0.47, 0.39, 0.28], 0.06))
    s.cyl(-1.0, -0.9, 0.15, 0.4, matte([0.50, 0.46, 0.38]))
    s.block(3.2, 1.6, 4.6, 2.4, 0.8, speckled([0.16, 0.18, 0.23], 0.05))
    s.block(4.5, -1.8, 4.95, -0.5, 1.6, matte([0.30, 0.20, 0.12]))
    s.start, s.goal = [0.5, -1.0], [3.0, 0.3]
    s.probe_floor(-1.5, 0.5)
    s.probe_floor(2.6, 0.0)
    s.probe(-1.9, 0.75, 1.8)
    s.probe(0.9, 0.35, 1.1)
    s.probe(1.5, 0.5, -1.5)
    s.covers = ["area_light_soft_shadows", "tiles_dark_grout", "carpet", "doorway_different_floor",
                "similar_colour_non_floor", "low_contrast_obstacles"]
    s.post = dict(jpeg=75)
    return s


def dashes_z(s, x0, x1, z0, z1, dash, gap, tex, skip=()):
    """Dashed paint along z from z0 to z1, leaving out the spans in skip."""
    z = z0
    while z < z1 - 1e-9:
        e = min(z + dash, z1)
        if not any(a < e and z < b for a, b in skip):
            s.marking(x0, z, x1, e, tex)
        z += dash + gap


def street_sun_parabolic():
    s = Scene("street_sun_parabolic", "tuning",
              "a street in low sun: buildings shade most of the asphalt with a long straight shadow edge, "
              "a lamp post's shadow crosses the road, dashed lines and a zebra crossing, a grey van and "
              "raised grey pavements",
              parabolic(**P_SAMPLE), 0.7, outdoor=True)
    outdoors(s, 200, 28)
    s.floor(-3.0, -12.0, 3.0, 12.0, asphalt([0.15, 0.15, 0.16]))
    white = paint([0.62, 0.62, 0.6])
    dashes_z(s, -0.06, 0.06, -12.0, 12.0, 1.5, 1.5, white, skip=[(2.3, 5.2)])
    for x0 in (-2.9, 2.78):
        s.marking(x0, -12.0, x0 + 0.12, 12.0, white)
    x = -2.6
    while x < 2.6:
        s.marking(x, 2.5, x + 0.5, 5.0, white)
        x += 1.0
    s.ground(matte(0.12))
    slabs = tiles(1.0, 0.012, granite([0.22, 0.22, 0.21], [0.27, 0.27, 0.26], 0.03),
                  granite([0.24, 0.24, 0.23], [0.29, 0.28, 0.27], 0.03), [0.16, 0.16, 0.16])
    kerb = concrete([0.33, 0.33, 0.32])
    for x0, x1, k0, k1 in ((-5.5, -3.15, -3.15, -3.0), (3.15, 5.5, 3.0, 3.15)):
        s.block(x0, -12.0, x1, 12.0, 0.12, slabs)
        s.block(k0, -12.0, k1, 12.0, 0.13, kerb)
    plaster = speckled([0.40, 0.32, 0.24], 0.06)
    s.block(-9.0, -12.0, -5.5, -1.5, 4.0, plaster)
    s.block(-9.0, 0.5, -5.5, 12.0, 4.0, plaster)
    s.block(5.5, -12.0, 9.0, 12.0, 6.0, speckled([0.30, 0.31, 0.34], 0.05))
    s.pole(-3.6, -0.5, 0.07, 5.0, matte([0.12, 0.13, 0.12]), top=(0.18, matte(0.5)))
    s.pole(3.6, 6.0, 0.07, 5.0, matte([0.12, 0.13, 0.12]), top=(0.18, matte(0.5)))
    s.vehicle(1.2, -7.0, 2.7, -2.2, 1.9, speckled([0.18, 0.18, 0.19], 0.03))
    s.vehicle(-2.7, 6.0, -1.1, 10.2, 1.4, speckled([0.07, 0.07, 0.08], 0.03))
    s.block(-1.0, 8.0, -0.6, 8.4, 0.9, matte([0.2, 0.2, 0.21]))   # a grey bollard box
    s.mast()
    s.start, s.goal = [-1.5, -3.0], [0.8, 6.0]
    s.probe_floor(-1.0, 1.0)
    s.probe_floor(1.8, 0.5)
    s.probe(4.0, 0.12, 1.0)
    s.probe(1.2, 0.5, -4.0)
    s.covers = ["sun_shadows", "long_hard_shadow", "asphalt_markings", "low_contrast_obstacles",
                "similar_colour_non_floor"]
    s.post = dict(noise=(4.0, 2))
    return s


def rover_workshop_planks():
    s = Scene("rover_workshop_planks", "tuning",
              "a rover in a workshop on oak planks: an elongated chassis with a front bumper frame, "
              "a mast, cables and mirror struts; a person next to it; a workbench of the floor's wood",
              hyperbolic(d=0.08, latus=0.07, f=520.0, rim_px=285.0), 0.75)
    s.ambient, s.diffuse = 0.08, 0.8
    oak = wood([0.36, 0.22, 0.11], [0.44, 0.28, 0.15], 0.14, 1.2, 0.003)
    s.floor(-4.0, -3.0, 3.5, 4.0, oak)
    s.ground(matte(0.1))
    room(s, -4.0, -3.0, 3.5, 4.0, 2.8, speckled([0.40, 0.40, 0.38], 0.04))
    ceiling(s, -4.2, -3.2, 3.7, 4.2, 2.8, matte(0.5))
    lamp_panel(s, 0.5, 1.0, 2.8, 1.0, 1.0)
    s.lights = [point_light(-2.6, s.y0 + 2.2, 0.2, 0.55), area_light(0.5, s.y0 + 2.75, 1.0, 0.55, 1.0, 1.0, 6, 6),
                point_light(1.5, s.y0 + 2.5, -2.0, 0.2, shadowless=True)]
    # the robot
    alu = matte([0.30, 0.30, 0.32], finish="F_Matte specular 0.4 roughness 0.02")
    dark = matte([0.05, 0.05, 0.06])
    s.block(-0.26, -0.46, 0.26, 0.46, 0.30, alu, role="body", base=0.16)
    s.block(-0.20, -0.40, 0.20, 0.40, 0.16, dark, role="body", base=0.06)
    s.wheels(((-0.33, -0.27), (0.27, 0.33)), (-0.32, 0.32), 0.09, 0.03)
    bar = matte([0.45, 0.06, 0.04], finish="F_Matte specular 0.3")
    for x0 in (-0.24, 0.20):
        s.block(x0, 0.46, x0 + 0.04, 1.00, 0.28, bar, role="body", base=0.24)
    s.block(-0.36, 0.96, 0.36, 1.02, 0.28, bar, role="body", base=0.24)
    s.block(-0.18, -0.42, 0.18, -0.20, 0.42, dark, role="body", base=0.30)           # battery box
    s.cyl(0.0, 0.36, 0.045, 0.38, matte(0.04), role="body", base=0.30)               # lidar
    s.camera_head(housing_r=0.03, mast_bottom=0.30, strut_angle=30.0)
    top = s.mirror["camera_y"] - 0.06
    s.cable([(0.0, top + 0.02, 0.0), (0.028, top, 0.0), (0.07, top - 0.2, 0.05), (0.12, s.y0 + 0.36, 0.12),
             (0.16, s.y0 + 0.305, 0.2), (0.2, s.y0 + 0.3, 0.3)], 0.006, [0.5, 0.05, 0.03])
    s.cable([(0.0, top + 0.02, 0.0), (-0.028, top, 0.0), (-0.06, top - 0.25, -0.06), (-0.10, s.y0 + 0.44, -0.22),
             (-0.12, s.y0 + 0.425, -0.3), (-0.13, s.y0 + 0.42, -0.4)], 0.005, [0.02, 0.02, 0.02])
    s.splits_floor = True
    # the room
    s.person(0.62, -0.15, -90, [0.10, 0.28, 0.12], [0.07, 0.09, 0.18])
    s.block(-3.95, -1.5, -2.7, 1.5, 0.9, wood([0.38, 0.24, 0.12], [0.42, 0.27, 0.14], 0.14, 1.2, 0.003))
    s.block(1.8, -2.95, 3.0, -1.8, 1.2, speckled([0.16, 0.21, 0.16], 0.04))
    s.block(2.8, 1.5, 3.45, 3.0, 1.1, matte([0.38, 0.04, 0.03], finish="F_Matte specular 0.3"))
    s.block(-1.6, 1.8, -1.1, 2.3, 0.4, speckled([0.34, 0.23, 0.12], 0.05))
    s.block(0.9, 2.2, 1.3, 2.6, 0.3, speckled([0.33, 0.22, 0.12], 0.05))
    s.start, s.goal = [-0.9, -0.8], [-2.3, 0.6]
    s.probe_floor(-1.5, -1.5)
    s.probe_floor(0.0, 1.13, body=0)
    s.probe(0.0, 0.30, -0.30, body=255)
    s.probe(0.0, 0.28, 0.99, body=255)
    s.covers = ["robot_body_elongated", "mast_cables_struts", "wood_planks", "person_near_robot",
                "similar_colour_non_floor", "low_contrast_obstacles"]
    s.post = dict(vignetting=1.5 * 285.0)
    return s


def lobby_glossy_grey():
    s = Scene("lobby_glossy_grey", "tuning",
              "a lobby with polished stone tiles and light grout reflecting walls, pillars and lamps, "
              "chrome stanchions next to the robot, seen by a grey camera",
              parabolic(latus=0.04, s=13000.0, rim_px=290.0), 0.6)
    s.ambient, s.diffuse = 0.1, 0.75
    stone = tiles(0.6, 0.006, marble([0.40, 0.39, 0.36], [0.35, 0.34, 0.32], 0.5, 0.5),
                  marble([0.46, 0.45, 0.42], [0.40, 0.39, 0.37], 0.5, 0.5), [0.62, 0.61, 0.58],
                  normal=None, finish=GLOSS)
    s.floor(-4.0, -3.5, 4.0, 4.5, glossy(stone))
    s.ground(matte(0.1))
    plaster = speckled([0.55, 0.54, 0.5], 0.03)
    s.wall(-4.12, -3.62, -4.0, 4.62, 3.2, plaster)
    s.wall(-4.12, -3.62, 4.12, -3.5, 3.2, plaster)
    s.wall(-4.12, 4.5, 4.12, 4.62, 3.2, plaster)
    s.wall(4.0, -3.62, 4.12, 4.62, 3.2, wood([0.12, 0.07, 0.04], [0.14, 0.08, 0.05], 0.2, 3.0, 0.004))
    ceiling(s, -4.3, -3.8, 4.3, 4.8, 3.2, matte(0.5))
    lamps = [(-1.0, -1.0), (1.5, 1.5), (-1.5, 3.0), (2.0, -2.2)]
    glowing_lamps(s, lamps, 3.05, 0.12)
    s.lights = [point_light(x, s.y0 + 3.05, z, 0.45, fade=(2.5, 2)) for x, z in lamps]
    s.lights.append(point_light(0, s.y0 + 2.0, 0, 0.12, shadowless=True))
    s.mast()
    for x, z in ((-1.8, 1.6), (2.0, -1.0)):
        s.cyl(x, z, 0.3, 3.2, matte([0.58, 0.57, 0.55], finish="F_Matte specular 0.5 roughness 0.01"))
    black = matte(0.03)
    posts = [(0.5, -0.65), (0.5, 0.15), (0.5, 0.95), (-0.35, 0.95)]
    for x, z in posts:
        s.pole(x, z, 0.025, 0.95, matte(0.5, finish=CHROME), base_r=0.17, base_tex=black,
               top=(0.035, matte(0.5, finish=CHROME)))
    for (xa, za), (xb, zb) in zip(posts, posts[1:]):   # belts above the viewpoint hide no floor
        if abs(xa - xb) < 1e-9:
            s.add((f"box {{ <{xa - 0.004:g}, {s.y0 + 0.85:g}, {za:g}>, <{xa + 0.004:g}, {s.y0 + 0.9:g}, {zb:g}> }}",
                   matte([0.35, 0.03, 0.03])))
        else:
            s.add((f"box {{ <{xb:g}, {s.y0 + 0.85:g}, {za - 0.004:g}>, <{xa:g}, {s.y0 + 0.9:g}, {za + 0.004:g}> }}",
                   matte([0.35, 0.03, 0.03])))
    s.block(-3.6, -1.0, -2.3, 1.5, 1.1, wood([0.22, 0.14, 0.08], [0.24, 0.15, 0.09], 0.2, 3.0, 0.004))
    s.block(2.2, 2.8, 3.8, 3.6, 0.45, speckled([0.38, 0.37, 0.35], 0.03))
    s.cyl(-2.6, -2.6, 0.3, 0.5, matte(0.05))
    s.add((f"sphere {{ 0, 0.3 scale <1, 1.4, 1> translate <-2.6, {s.y0 + 0.85:g}, -2.6> }}",
           texture("pigment { granite scale 0.1 color_map { [0 rgb <0.03, 0.12, 0.04>] [1 rgb <0.1, 0.25, 0.08>] } }")))
    s.start, s.goal = [-0.8, -0.6], [1.2, 3.2]
    s.probe_floor(-1.0, 0.0)
    s.probe_floor(1.5, -0.2)
    s.probe(2.5, 0.45, 3.2)
    s.probe(-2.3, 0.5, 0.2)
    s.covers = ["glossy_floor", "tiles_light_grout", "thin_struts_near_robot", "floor_changes_with_distance",
                "low_contrast_obstacles"]
    s.post = dict(grey=True, noise=(3.0, 4))
    return s


def warehouse_1280_hyperbolic():
    s = Scene("warehouse_1280_hyperbolic", "tuning",
              "a warehouse at 1280x1024: worn concrete with saw-cut joints, painted lanes and a green walkway, "
              "pools of light from high-bay lamps, racks, pallets and a pillar of the concrete's colour",
              hyperbolic(d=0.12, latus=0.09, f=950.0, rim_px=490.0), 0.9, size=(1280, 1024))
    s.ambient, s.diffuse = 0.05, 0.85
    conc = [0.30, 0.29, 0.27]
    worn = granite(mul(conc, 0.8), mul(conc, 1.05), 0.04)
    clean = granite(mul(conc, 0.95), mul(conc, 1.1), 0.04)
    floor_tex = (f"texture {{ pigment {{ function {{ F_Grid(x, y, z, 4, 0.006) }} pigment_map {{ "
                 f"[0.5 bozo scale 2.5 pigment_map {{ [0.2 {clean}] [0.8 {worn}] }}] [0.5 {rgb(mul(conc, 0.4))}] }} }} "
                 f"normal {{ granite 0.1 scale 0.02 }} finish {{ F_Matte }} }}")
    s.floor(-8.0, -8.0, 8.0, 8.0, floor_tex)
    s.ground(matte(0.1))
    yellow = paint([0.45, 0.34, 0.02])
    s.marking(-1.6, -8.0, -0.6, 8.0, paint([0.07, 0.19, 0.10]))
    for x0 in (-1.75, -0.55, 1.7, -4.1):
        s.marking(x0, -8.0, x0 + 0.1, 8.0, yellow)
    for x0 in (-3.9, 1.9):
        z = -6.0
        while z < 6.0:   # hatched stripes in front of the racks
            s.marking(x0, z, x0 + 0.12, z + 0.25, yellow)
            z += 0.6
    room(s, -8.0, -8.0, 8.0, 8.0, 6.0, speckled([0.20, 0.23, 0.27], 0.05))
    ceiling(s, -8.2, -8.2, 8.2, 8.2, 6.0, matte(0.05))
    lamps = [(0.0, 0.3), (0.0, 5.5), (0.0, -5.0), (5.5, 0.0), (-6.5, 0.0)]
    glowing_lamps(s, lamps, 5.2, 0.3, disc=True)
    s.lights = [point_light(x, s.y0 + 5.1, z, 1.1, fade=(2.0, 2)) for x, z in lamps]
    s.lights.append(point_light(0, s.y0 + 4.0, 0, 0.05, shadowless=True))
    s.mast()
    rack = texture("pigment { gradient y color_map { [0 rgb <0.06, 0.1, 0.25>] [0.08 rgb <0.06, 0.1, 0.25>] "
                   "[0.08 rgb <0.3, 0.2, 0.1>] [1 rgb <0.25, 0.17, 0.09>] } scale 1.0 }")
    s.block(2.0, -6.0, 3.2, 6.0, 3.0, rack)
    s.block(-5.5, -6.0, -4.3, 6.0, 3.0, rack)
    s.block(0.8, 2.5, 1.8, 3.7, 1.2, speckled([0.30, 0.28, 0.25], 0.05))
    s.block(-2.8, -3.0, -1.8, -2.0, 0.5, speckled([0.31, 0.29, 0.26], 0.05))
    s.block(-0.25, -5.2, 0.15, -4.8, 6.0, concrete([0.31, 0.30, 0.28]))
    s.block(0.6, -2.4, 1.4, -1.6, 1.6, matte([0.45, 0.3, 0.02], finish="F_Matte specular 0.3"))   # a forklift
    s.start, s.goal = [-1.0, 1.5], [0.8, -6.5]
    s.probe_floor(-2.5, 0.5)
    s.probe_floor(1.0, 5.0)
    s.probe(1.3, 1.2, 3.1)
    s.probe(-2.3, 0.5, -2.5)
    s.covers = ["floor_changes_with_distance", "concrete_joints", "painted_lanes", "low_contrast_obstacles",
                "similar_colour_non_floor"]
    s.post = dict(vignetting=1.7 * 490.0, jpeg=80)
    return s


def corridor_crop_carpet():
    s = Scene("corridor_crop_carpet", "tuning",
              "an office corridor with carpet tiles, doorways into a room with beech planks and a kitchenette "
              "with tiles; the mirror circle cut by the frame's top and left edges",
              parabolic(**P_SAMPLE), 0.7)
    s.render_size, s.crop = (1100, 800), (290, 150)
    s.ambient, s.diffuse = 0.08, 0.8
    s.floor(-1.0, -6.0, 1.0, 6.0, carpet([0.10, 0.12, 0.16], [0.18, 0.20, 0.25]))
    s.floor(-1.12, -0.3, -1.0, 0.7, matte([0.2, 0.2, 0.2]))
    s.floor(1.0, 1.5, 1.12, 2.4, matte([0.2, 0.2, 0.2]))
    s.floor(-5.0, -3.0, -1.12, 3.0, wood([0.45, 0.33, 0.2], [0.5, 0.37, 0.23], 0.12, 1.0, 0.002))
    s.floor(1.12, 0.5, 4.0, 4.0, tiles(0.3, 0.006, granite([0.52, 0.52, 0.5], [0.56, 0.56, 0.54], 0.05),
                                        granite([0.5, 0.5, 0.49], [0.55, 0.55, 0.53], 0.05), [0.12, 0.12, 0.12]))
    s.ground(matte(0.1))
    wall = speckled([0.30, 0.32, 0.36], 0.04)
    room(s, -1.0, -6.0, 1.0, 6.0, 2.6, wall, doors=[("x0", -0.3, 0.7), ("x1", 1.5, 2.4)])
    room(s, -5.0, -3.0, -1.12, 3.0, 2.6, speckled([0.5, 0.48, 0.44], 0.04), doors=[("x1", -0.42, 0.82)])
    room(s, 1.12, 0.5, 4.0, 4.0, 2.6, speckled([0.55, 0.55, 0.55], 0.03), doors=[("x0", 1.38, 2.52)])
    ceiling(s, -5.2, -6.2, 4.2, 6.2, 2.6, matte(0.5))
    lights = [(0.0, -3.0), (0.0, 0.0), (0.0, 3.0), (-3.0, 0.0), (2.5, 2.2)]
    for x, z in lights:
        lamp_panel(s, x, z, 2.6, 0.6, 0.6)
    s.lights = [area_light(x, s.y0 + 2.55, z, 0.4, 0.6, 0.6, 5, 5) for x, z in lights]
    s.mast()
    # an open door leaf in the room, against the doorway's edge
    s.block(-1.95, 0.7, -1.12, 0.74, 2.0, speckled([0.45, 0.3, 0.16], 0.04))
    s.cyl(0.72, -2.0, 0.15, 1.1, matte([0.5, 0.5, 0.52]))
    s.cyl(-0.8, 3.5, 0.14, 0.45, matte([0.12, 0.14, 0.18]))
    s.block(0.35, 4.5, 0.9, 5.2, 0.9, speckled([0.2, 0.22, 0.27], 0.04))
    s.block(-4.9, -2.9, -3.2, -2.2, 0.75, matte([0.25, 0.25, 0.27]))
    s.block(3.4, 0.55, 3.95, 3.0, 0.9, matte([0.6, 0.6, 0.6]))
    s.start, s.goal = [0.3, -2.5], [-2.5, 0.2]
    s.probe_floor(-0.5, 1.0)
    s.probe_floor(-2.0, 0.3)
    s.probe_floor(1.6, 3.2)
    s.probe(1.0, 0.5, -1.0)
    s.covers = ["carpet", "wood_planks", "tiles_dark_grout", "doorway_different_floor", "area_light_soft_shadows",
                "similar_colour_non_floor"]
    s.post = dict(vignetting=1.6 * 285.0)
    return s


def park_path_sun():
    s = Scene("park_path_sun", "tuning",
              "a park: sand-coloured paving with light joints through a dry lawn of nearly its colour, "
              "trees casting sun shadows across the path, a person standing by the robot, a bench and a bin",
              hyperbolic(**H_SAMPLE), 0.7, outdoor=True)
    outdoors(s, 225, 35)
    pave = tiles(0.5, 0.01, granite([0.36, 0.30, 0.21], [0.42, 0.36, 0.26], 0.04),
                 granite([0.39, 0.33, 0.23], [0.45, 0.38, 0.28], 0.04), [0.52, 0.48, 0.40])
    s.floor(-1.25, -9.0, 1.25, 9.0, pave)
    s.floor(1.25, -1.0, 9.0, 1.0, pave)
    s.ground(lawn([0.30, 0.27, 0.13], [0.36, 0.31, 0.17]))
    for x, z, h, cr in ((-2.2, -2.0, 2.6, 1.7), (2.6, 2.6, 2.8, 1.9), (-2.0, 3.8, 2.5, 1.5), (2.3, -4.2, 2.7, 1.8),
                        (-2.6, -6.5, 2.4, 1.6)):
        s.tree(x, z, 0.17, h, cr)
    s.mast()
    s.person(-0.45, 0.45, 150, [0.45, 0.12, 0.05], [0.2, 0.18, 0.14])
    s.block(1.55, -3.0, 2.05, -1.6, 0.45, speckled([0.25, 0.15, 0.08], 0.05))
    s.block(1.95, -3.0, 2.05, -1.6, 0.85, speckled([0.25, 0.15, 0.08], 0.05))
    s.cyl(-1.65, 1.2, 0.22, 0.85, matte([0.05, 0.16, 0.08]))
    s.start, s.goal = [0.6, -2.5], [4.5, 0.2]
    s.probe_floor(0.5, 1.5)
    s.probe_floor(-0.8, -1.5)
    s.probe_floor(-2.0, 0.5, label=0)
    s.probe(1.8, 0.45, -2.3)
    s.covers = ["sun_shadows", "tiles_light_grout", "similar_colour_non_floor", "person_near_robot"]
    s.post = dict(jpeg=65)
    return s


def tabletop_mat_body():
    s = Scene("tabletop_mat_body", "tuning",
              "a table-top robot on a green cutting mat with grid lines: an elongated chassis with a laser "
              "rig, mast, cables; blocks, one of the mat's green; the table's edge over a green-grey floor",
              parabolic(latus=0.03, s=16000.0, rim_px=280.0), 0.30)
    s.ambient, s.diffuse = 0.1, 0.8
    s.floor(-1.0, -0.7, 1.0, 0.7, wood([0.42, 0.31, 0.18], [0.45, 0.33, 0.2], 0.3, 2.0, 0.0015))
    mat = (f"texture {{ pigment {{ function {{ max(F_Grid(x, y, z, 0.05, 0.0012), 0.6 * F_Grid(x, y, z, 0.01, 0.0006)) }} "
           f"color_map {{ [0 rgb <0.03, 0.16, 0.08>] [0.6 rgb <0.14, 0.30, 0.18>] [1 rgb <0.3, 0.45, 0.32>] }} }} "
           f"finish {{ F_Matte specular 0.2 roughness 0.05 }} }}")
    s.marking(-0.8, -0.55, 0.8, 0.55, mat)
    s.add((f"box {{ <-1.0, {s.y0 - 0.76:g}, -0.7>, <1.0, {s.y0 - 0.011:g}, 0.7> }}", matte([0.3, 0.22, 0.13])))
    s.ground(texture("pigment { granite scale 0.05 color_map { [0 rgb <0.07, 0.12, 0.09>] [1 rgb <0.1, 0.16, 0.12>] } }"),
             depth=0.75)
    room(s, -3.0, -2.5, 3.0, 2.5, 2.5 - 0.75, speckled([0.45, 0.45, 0.42], 0.03))
    s.lights = [point_light(0.45, s.y0 + 0.8, -0.35, 0.5), area_light(-0.5, s.y0 + 1.7, 0.5, 0.45, 0.8, 0.8, 5, 5),
                point_light(0, s.y0 + 1.5, 0, 0.1, shadowless=True)]
    # the robot
    grey = matte([0.25, 0.25, 0.27], finish="F_Matte specular 0.3")
    s.block(-0.07, -0.12, 0.07, 0.12, 0.07, grey, role="body", base=0.03)
    s.wheels(((-0.085, -0.072), (0.072, 0.085)), (-0.07, 0.07), 0.03, 0.02)
    s.block(-0.03, 0.06, 0.03, 0.11, 0.11, matte([0.35, 0.05, 0.03]), role="body", base=0.07)   # the laser rig
    s.add((f"cylinder {{ <0, {s.y0 + 0.09:g}, 0.11>, <0, {s.y0 + 0.09:g}, 0.125>, 0.012 }}", matte(0.02)), "body")
    s.camera_head(housing_r=0.012, housing_len=0.04, mast_r=0.007, mast_bottom=0.07, struts=0)
    top = s.mirror["camera_y"] - 0.04
    s.cable([(0.0, top + 0.01, 0.0), (0.01, top, 0.0), (0.02, top - 0.03, 0.02), (0.025, s.y0 + 0.09, 0.07),
             (0.02, s.y0 + 0.1, 0.09), (0.01, s.y0 + 0.1, 0.1)], 0.0018, [0.02, 0.02, 0.02])
    s.cable([(0.0, top + 0.01, 0.0), (-0.01, top, 0.0), (-0.025, top - 0.04, -0.02), (-0.04, s.y0 + 0.075, -0.08),
             (-0.045, s.y0 + 0.072, -0.1), (-0.05, s.y0 + 0.07, -0.11)], 0.0018, [0.4, 0.25, 0.02])
    # blocks on the mat
    s.block(0.18, -0.05, 0.24, 0.01, 0.06, matte([0.04, 0.17, 0.09]))
    s.block(-0.3, 0.15, -0.22, 0.23, 0.08, matte([0.45, 0.32, 0.16]))
    s.block(0.1, 0.3, 0.22, 0.36, 0.04, matte([0.05, 0.1, 0.3]))
    s.cyl(-0.15, -0.3, 0.035, 0.1, matte([0.4, 0.04, 0.03]))
    s.block(0.35, -0.45, 0.45, -0.35, 0.05, matte([0.06, 0.14, 0.08]))
    s.start, s.goal = [-0.25, -0.2], [0.4, 0.25]
    s.probe_floor(0.3, 0.1)
    s.probe_floor(-0.9, 0.0)
    s.probe(0.0, 0.07, -0.08, body=255)
    s.probe(0.21, 0.06, -0.02)
    s.covers = ["robot_body_elongated", "mast_cables_struts", "grid_lines", "similar_colour_non_floor",
                "low_contrast_obstacles", "drop_off"]
    s.post = dict(noise=(5.0, 8))
    return s


# --- the held-back evaluation scenes ---

def apartment_doorway_parabolic():
    s = Scene("apartment_doorway_parabolic", "evaluation",
              "a living room on walnut planks with a rug, a leather sofa and a bookshelf of the wood's colour, "
              "a person right next to the robot, and a doorway into a kitchen with slate tiles and light grout",
              parabolic(latus=0.06, s=9000.0, rim_px=292.0), 0.65)
    s.ambient, s.diffuse = 0.07, 0.8
    walnut = wood([0.20, 0.12, 0.07], [0.26, 0.16, 0.09], 0.2, 1.8, 0.003)
    s.floor(-3.5, -2.0, 2.5, 3.5, walnut)
    s.floor(-0.6, -2.12, 0.5, -2.0, matte([0.3, 0.28, 0.25]))
    slate = tiles(0.3, 0.006, granite([0.08, 0.08, 0.09], [0.12, 0.12, 0.12], 0.03),
                  granite([0.10, 0.09, 0.09], [0.14, 0.13, 0.13], 0.03), [0.42, 0.40, 0.37])
    s.floor(-3.5, -5.0, 2.5, -2.12, slate)
    rug = (f"texture {{ pigment {{ gradient x color_map {{ [0 rgb <0.32, 0.08, 0.06>] [0.5 rgb <0.32, 0.08, 0.06>] "
           f"[0.5 rgb <0.4, 0.28, 0.16>] [0.6 rgb <0.4, 0.28, 0.16>] [0.6 rgb <0.32, 0.08, 0.06>] }} scale 0.4 }} "
           f"normal {{ bumps 0.7 scale 0.004 }} finish {{ F_Matte }} }}")
    s.marking(-2.2, 0.6, -0.6, 2.4, rug, height=0.003)
    s.ground(matte(0.1))
    room(s, -3.5, -2.0, 2.5, 3.5, 2.5, speckled([0.50, 0.47, 0.40], 0.03), doors=[("z0", -0.6, 0.5)])
    room(s, -3.5, -5.0, 2.5, -2.12, 2.5, speckled([0.55, 0.55, 0.52], 0.03), doors=[("z1", -0.6, 0.5)])
    ceiling(s, -3.7, -5.2, 2.7, 3.7, 2.5, matte(0.55))
    lamp_panel(s, -0.5, 0.8, 2.5, 0.8, 0.8)
    lamp_panel(s, -0.5, -3.6, 2.5, 0.8, 0.5)
    s.lights = [area_light(-0.5, s.y0 + 2.45, 0.8, 0.5, 0.8, 0.8, 6, 6),
                area_light(2.3, s.y0 + 1.4, 1.0, 0.45, 1.2, 1.5, 4, 6, vertical=True),
                area_light(-0.5, s.y0 + 2.45, -3.6, 0.4, 0.8, 0.5, 6, 4)]
    s.mast()
    leather = matte([0.21, 0.12, 0.07], finish="F_Matte specular 0.3 roughness 0.02")
    s.block(-3.4, -1.0, -2.55, 1.6, 0.45, leather)
    s.block(-3.4, -1.0, -3.1, 1.6, 0.85, leather)
    s.block(1.95, 1.0, 2.45, 3.2, 1.9, wood([0.2, 0.12, 0.07], [0.24, 0.15, 0.08], 0.25, 0.4, 0.01))
    s.cyl(-1.4, -0.9, 0.25, 0.4, matte([0.25, 0.2, 0.14], "bumps 0.4 scale 0.01"))
    s.block(-3.45, -4.95, 2.45, -4.35, 0.9, speckled([0.55, 0.55, 0.53], 0.02))   # kitchen units
    s.block(1.9, -4.35, 2.45, -2.5, 0.9, speckled([0.55, 0.55, 0.53], 0.02))
    s.person(0.25, 0.28, -140, [0.35, 0.35, 0.38], [0.05, 0.05, 0.06])
    s.start, s.goal = [-1.0, 0.2], [0.2, -3.5]
    s.probe_floor(-1.5, 1.5)
    s.probe_floor(1.0, -1.0)
    s.probe_floor(0.4, -3.0)
    s.probe(-2.9, 0.45, 0.3)
    s.covers = ["wood_planks", "tiles_light_grout", "doorway_different_floor", "area_light_soft_shadows",
                "similar_colour_non_floor", "person_near_robot", "rug"]
    s.post = dict(jpeg=70)
    return s


def parking_sun_hyperbolic():
    s = Scene("parking_sun_hyperbolic", "evaluation",
              "a car park in a low evening sun: a hedge's and a lamp post's long shadows across the asphalt, "
              "bay lines and arrows, parked cars (one the asphalt's grey), low concrete wheel stops",
              hyperbolic(d=0.11, latus=0.12, f=400.0, rim_px=280.0), 0.8, outdoor=True)
    outdoors(s, 300, 16, (2.2, 1.8, 1.3))
    s.floor(-7.0, -7.0, 7.0, 7.0, asphalt([0.13, 0.13, 0.135]))
    white = paint([0.6, 0.6, 0.58])
    for z0, z1 in ((-7.0, -2.0), (2.0, 7.0)):
        for x in (-6.25, -3.75, -1.25, 1.25, 3.75, 6.25):
            s.marking(x - 0.05, z0, x + 0.05, z1, white)
        zz = -2.1 if z0 < 0 else 2.0
        s.marking(-6.3, zz, 6.3, zz + 0.1, white)
    s.marking(-3.65, 2.1, -1.35, 7.0, paint([0.04, 0.12, 0.35]))
    for x0 in (-5.0, 2.0):   # arrows in the aisle
        s.marking(x0, -0.1, x0 + 1.5, 0.1, white)
        s.add((f"prism {{ linear_sweep linear_spline {s.y0 - 0.005:g}, {s.y0 + 0.0005:g}, 4, "
               f"<{x0 + 1.5:g}, -0.35>, <{x0 + 2.1:g}, 0>, <{x0 + 1.5:g}, 0.35>, <{x0 + 1.5:g}, -0.35> }}", white),
              "free")
    s.ground(lawn([0.12, 0.22, 0.07]))
    s.block(7.6, -9.0, 8.4, 9.0, 2.6, HEDGE)
    s.block(-9.0, -9.0, 8.4, -8.2, 2.0, HEDGE)
    s.pole(-3.0, 1.2, 0.08, 6.0, matte([0.2, 0.2, 0.21]), base_r=0.15, top=(0.25, matte(0.6)))
    s.vehicle(-6.0, -6.6, -4.0, -2.6, 1.45, speckled([0.35, 0.35, 0.37], 0.03))
    s.vehicle(-1.0, -6.8, 1.0, -2.5, 1.5, speckled([0.13, 0.13, 0.14], 0.03))
    s.vehicle(4.0, 2.4, 6.0, 6.6, 1.45, speckled([0.30, 0.02, 0.02], 0.03))
    s.vehicle(1.5, 2.3, 3.5, 7.0, 2.1, speckled([0.5, 0.5, 0.48], 0.02))
    for x in (-5.0, 5.0):   # wheel stops in the empty bays
        s.block(x - 0.9, -6.6 if x < 0 else 6.3, x + 0.9, -6.45 if x < 0 else 6.45, 0.12, concrete([0.15, 0.15, 0.15]))
    s.block(-0.9, 6.3, 0.9, 6.45, 0.12, concrete([0.15, 0.15, 0.15]))
    s.block(1.6, -6.6, 3.4, -6.45, 0.12, concrete([0.15, 0.15, 0.15]))
    s.mast()
    s.start, s.goal = [-2.0, -0.8], [2.5, -4.0]
    s.probe_floor(1.0, 0.8)
    s.probe_floor(-4.5, 0.8)
    s.probe(0.0, 0.12, 6.38)
    s.probe(-1.0, 0.5, -4.0)
    s.covers = ["sun_shadows", "long_hard_shadow", "asphalt_markings", "low_contrast_obstacles"]
    s.post = dict(noise=(5.0, 12))
    return s


def vehicle_body_road():
    s = Scene("vehicle_body_road", "evaluation",
              "a mirror on a car's roof on a country road: roof, roof-rack bars and rails, bonnet and "
              "wing mirrors seen around the blind spot, road seen between the rack's bars, trees' sun shadows",
              hyperbolic(**H_SAMPLE), 1.55, outdoor=True)
    outdoors(s, 200, 40)
    s.floor(-4.8, -40.0, 3.2, 40.0, asphalt([0.14, 0.14, 0.145]))   # two lanes and a shoulder on the right
    dashes_z(s, -1.66, -1.54, -40.0, 40.0, 3.0, 6.0, paint([0.5, 0.38, 0.05]))
    for x0 in (-4.7, 1.4):
        s.marking(x0, -40.0, x0 + 0.12, 40.0, paint([0.6, 0.6, 0.58]))
    s.ground(lawn([0.14, 0.24, 0.07], [0.25, 0.27, 0.1]))
    s.block(-8.0, -40.0, -7.0, 40.0, 1.8, HEDGE)
    s.block(5.0, -40.0, 6.0, 40.0, 1.8, HEDGE)
    for z in (-14.0, -4.0, 6.0, 15.0):
        s.tree(-5.8, z, 0.25, 4.5, 2.2)
    s.tree(4.2, 1.0, 0.22, 4.0, 2.0)
    # the vehicle: F1 is 1.55 m above the road, the roof 0.45 m below F1
    paint_car = matte([0.42, 0.42, 0.44], finish="F_Matte specular 0.6 roughness 0.005 reflection 0.05")
    glass = matte([0.03, 0.035, 0.04], finish="F_Matte specular 0.8 roughness 0.002 reflection 0.1")
    y = s.y0
    s.add([(f"box {{ <-0.85, {y + 0.25:g}, -2.0>, <0.85, {y + 0.85:g}, 2.2> }}", paint_car),     # lower body, bonnet
           (f"box {{ <-0.72, {y + 0.85:g}, -1.3>, <0.72, {y + 1.05:g}, 1.1> }}", glass),         # windows
           (f"box {{ <-0.68, {y + 1.05:g}, -0.8>, <0.68, {y + 1.10:g}, 0.9> }}", paint_car),     # roof
           (f"box {{ <-0.99, {y + 0.8:g}, 0.95>, <-0.85, {y + 0.95:g}, 1.05> }}", paint_car),    # wing mirrors
           (f"box {{ <0.85, {y + 0.8:g}, 0.95>, <0.99, {y + 0.95:g}, 1.05> }}", paint_car)], "body")
    s.wheels(((-0.86, -0.62), (0.62, 0.86)), (-1.3, 1.5), 0.32, 0.03)
    rack = matte([0.05, 0.05, 0.05], finish="F_Matte specular 0.4")
    rack_y0, rack_y1 = y + 1.13, y + 1.16
    for z0 in (-0.45, 0.40):
        s.add((f"box {{ <-0.86, {rack_y0:g}, {z0:g}>, <0.86, {rack_y1:g}, {z0 + 0.05:g}> }}", rack), "body")
    for x0 in (-0.86, 0.80):
        s.add((f"box {{ <{x0:g}, {rack_y0:g}, -0.45>, <{x0 + 0.06:g}, {rack_y1:g}, 0.45> }}", rack), "body")
    for x0 in (-0.66, 0.6):   # the rack's feet on the roof
        for z0 in (-0.45, 0.40):
            s.add((f"box {{ <{x0:g}, {y + 1.1:g}, {z0:g}>, <{x0 + 0.06:g}, {rack_y0:g}, {z0 + 0.05:g}> }}", rack), "body")
    s.camera_head(housing_r=0.035, mast_r=0.025, mast_bottom=1.10, struts=4, strut_angle=45.0)
    top = s.mirror["camera_y"] - 0.06
    s.cable([(0.0, top + 0.02, 0.0), (0.03, top, 0.0), (0.05, top - 0.15, 0.03), (0.1, y + 1.11, 0.1),
             (0.3, y + 1.105, 0.5), (0.5, y + 1.1, 0.85)], 0.007, [0.02, 0.02, 0.02])
    s.splits_floor = True
    s.start, s.goal = [-3.5, -1.2], [-3.9, 1.6]
    s.probe_floor(-3.6, 0.0)
    s.probe_floor(-2.6, 0.0, body=0)
    s.probe(0.3, 1.10, -0.2, body=255)
    s.probe(0.0, 0.85, 1.8, body=255)
    s.probe_floor(2.7, 0.0, body=0)
    s.probe_floor(3.6, -6.0, label=0)
    s.covers = ["vehicle_body", "mast_cables_struts", "sun_shadows", "asphalt_markings"]
    s.post = dict(vignetting=1.5 * 287.0)
    return s


def atrium_glossy_1280():
    s = Scene("atrium_glossy_1280", "evaluation",
              "an atrium at 1280x1024, grey camera: polished black granite with light joints mirroring white "
              "walls, columns and lit windows; black planters and benches on the black floor; a sign on a "
              "thin pole by the robot",
              hyperbolic(d=0.09, latus=0.08, f=760.0, rim_px=495.0), 0.8, size=(1280, 1024))
    s.ambient, s.diffuse = 0.1, 0.75
    granite_floor = tiles(0.8, 0.005, marble([0.05, 0.05, 0.055], [0.09, 0.085, 0.085], 0.2, 1.0),
                          marble([0.06, 0.06, 0.065], [0.1, 0.095, 0.095], 0.2, 1.0), [0.35, 0.34, 0.32],
                          normal=None, finish="F_Matte specular 0.8 roughness 0.002 reflection { 0.08, 0.6 fresnel on } "
                                              "conserve_energy")
    s.floor(-6.0, -6.0, 6.0, 6.0, glossy(granite_floor))
    s.ground(matte(0.1))
    white = speckled([0.62, 0.62, 0.6], 0.02)
    s.wall(-6.12, -6.12, -6.0, 6.12, 6.0, white)
    s.wall(6.0, -6.12, 6.12, 6.12, 6.0, white)
    s.wall(-6.0, -6.12, 6.0, -6.0, 6.0, white)
    s.wall(-6.0, 6.0, 6.0, 6.12, 6.0, white)
    for x in (-4.0, -1.0, 2.0):   # lit windows on the far wall
        s.add((f"box {{ <{x:g}, {s.y0 + 0.6:g}, 5.99>, <{x + 2.0:g}, {s.y0 + 4.5:g}, 6.0> }}",
               "texture { pigment { rgb <0.9, 0.95, 1> } finish { ambient 1.1 diffuse 0 } } no_shadow"))
    ceiling(s, -6.2, -6.2, 6.2, 6.2, 6.0, matte(0.4))
    spots = [(-2.0, -2.0), (2.5, -1.5), (-1.5, 2.5), (2.0, 3.0), (0.3, 0.2)]
    glowing_lamps(s, spots, 5.8, 0.15)
    s.lights = [point_light(x, s.y0 + 5.8, z, 0.9, fade=(3.0, 2)) for x, z in spots]
    s.lights.append(area_light(0, s.y0 + 2.5, 6.5, 0.5, 6.0, 3.0, 6, 4, vertical=False))
    s.mast()
    for x, z in ((-3.0, -3.0), (3.0, -3.0), (-3.0, 3.0), (3.0, 3.0)):
        s.cyl(x, z, 0.35, 6.0, matte([0.6, 0.6, 0.58], finish="F_Matte specular 0.4"))
    s.cyl(1.5, -1.0, 0.4, 0.5, matte(0.025, finish="F_Matte specular 0.6 roughness 0.01"))
    s.add((f"sphere {{ 0, 0.38 scale <1, 1.5, 1> translate <1.5, {s.y0 + 1.0:g}, -1.0> }}",
           texture("pigment { granite scale 0.1 color_map { [0 rgb <0.02, 0.08, 0.03>] [1 rgb <0.06, 0.16, 0.05>] } }")))
    s.cyl(-1.2, 1.8, 0.35, 0.45, matte(0.03, finish="F_Matte specular 0.6 roughness 0.01"))
    s.block(-4.5, 1.0, -2.5, 2.0, 1.1, wood([0.15, 0.1, 0.07], [0.17, 0.11, 0.07], 0.3, 2.0, 0.004))
    s.block(0.8, 2.0, 2.6, 2.5, 0.45, matte(0.06, finish="F_Matte specular 0.4"))
    s.pole(0.42, 0.3, 0.015, 1.6, matte(0.5, finish=CHROME), base_r=0.2, base_tex=matte(0.04),
           top=(0.03, matte(0.5, finish=CHROME)))
    s.add((f"box {{ <0.3, {s.y0 + 1.2:g}, 0.29>, <0.7, {s.y0 + 1.6:g}, 0.31> }}", matte([0.6, 0.58, 0.5])))
    s.start, s.goal = [-1.0, -0.8], [2.6, 0.5]
    s.probe_floor(-1.5, 0.5)
    s.probe_floor(1.0, -3.5)
    s.probe(-1.2, 0.45, 1.8)
    s.probe(1.7, 0.45, 2.25)
    s.covers = ["glossy_floor", "tiles_light_grout", "floor_changes_with_distance", "low_contrast_obstacles",
                "thin_struts_near_robot"]
    s.post = dict(vignetting=1.8 * 495.0, grey=True, noise=(4.0, 14))
    return s


def hotel_corridor_crop():
    s = Scene("hotel_corridor_crop", "evaluation",
              "a hotel corridor with a patterned red carpet between walls of nearly its red, a doorway into a "
              "bathroom with white tiles and dark grout, a luggage trolley and a housekeeping cart; the mirror "
              "circle cut by the frame's right and bottom edges",
              hyperbolic(**H_SAMPLE), 0.7)
    s.render_size, s.crop = (1200, 1000), (60, 150)
    s.ambient, s.diffuse = 0.08, 0.8
    def pile(c):
        return f"granite scale 0.012 color_map {{ [0 {rgb(mul(c, 0.8))}] [1 {rgb(mul(c, 1.15))}] }}"
    pattern = (f"texture {{ pigment {{ hexagon pigment {{ {pile([0.22, 0.035, 0.03])} }} "
               f"pigment {{ {pile([0.27, 0.12, 0.04])} }} pigment {{ {pile([0.16, 0.025, 0.02])} }} scale 0.09 }} "
               f"normal {{ bumps 0.9 scale 0.004 }} finish {{ F_Matte }} }}")
    s.floor(-7.0, -0.9, 7.0, 0.9, pattern)
    s.floor(0.8, 0.9, 1.7, 1.02, matte([0.35, 0.3, 0.25]))
    s.floor(0.2, 1.02, 2.6, 3.4, tiles(0.2, 0.004, granite([0.55, 0.55, 0.54], [0.6, 0.6, 0.59], 0.05),
                                        granite([0.53, 0.53, 0.52], [0.58, 0.58, 0.57], 0.05), [0.07, 0.07, 0.07]))
    s.ground(matte(0.1))
    paper = texture(f"pigment {{ gradient x color_map {{ [0 {rgb([0.2, 0.04, 0.04])}] [0.5 {rgb([0.2, 0.04, 0.04])}] "
                    f"[0.5 {rgb([0.24, 0.06, 0.05])}] [1 {rgb([0.24, 0.06, 0.05])}] }} scale 0.1 }}")
    room(s, -7.0, -0.9, 7.0, 0.9, 2.5, paper, doors=[("z1", 0.8, 1.7)])
    room(s, 0.2, 1.02, 2.6, 3.4, 2.5, speckled([0.55, 0.55, 0.55], 0.02), doors=[("z0", 0.68, 1.82)])
    ceiling(s, -7.2, -1.1, 7.2, 3.6, 2.5, matte(0.5))
    lights = [(-4.0, 0.0), (0.0, 0.0), (4.0, 0.0), (1.4, 2.2)]
    for x, z in lights:
        lamp_panel(s, x, z, 2.5, 0.5, 0.5)
    s.lights = [area_light(x, s.y0 + 2.45, z, 0.45, 0.5, 0.5, 5, 5) for x, z in lights]
    s.lights += [point_light(x, s.y0 + 1.9, -0.8, 0.12, fade=(0.8, 2)) for x in (-2.0, 2.0, 6.0)]
    s.mast()
    s.block(-2.5, -0.8, -1.8, -0.3, 1.0, matte([0.34, 0.24, 0.05], finish="F_Matte specular 0.6 roughness 0.01"))
    s.block(3.0, 0.3, 4.0, 0.85, 1.0, speckled([0.2, 0.05, 0.05], 0.04))
    s.block(1.9, 2.6, 2.55, 3.35, 0.85, matte(0.6))
    s.start, s.goal = [-1.2, 0.2], [1.6, 1.6]
    s.probe_floor(-0.8, -0.4)
    s.probe_floor(1.4, 1.5)
    s.probe(3.5, 0.5, 0.3)
    s.probe(0.5, 0.5, -0.9)
    s.covers = ["carpet", "tiles_dark_grout", "doorway_different_floor", "area_light_soft_shadows",
                "similar_colour_non_floor", "low_contrast_obstacles"]
    s.post = dict(jpeg=60)
    return s


def garden_deck_parabolic():
    s = Scene("garden_deck_parabolic", "evaluation",
              "a weathered wooden deck in a dry lawn of nearly its grey, pergola slats striping it with sun "
              "shadows, a parasol's thin pole right by the robot, planters and a barbecue",
              parabolic(**P_SAMPLE), 0.7, outdoor=True)
    outdoors(s, 120, 50)
    deck = wood([0.24, 0.21, 0.17], [0.29, 0.26, 0.21], 0.12, 2.4, 0.006)
    s.floor(-3.0, -2.5, 3.0, 3.0, deck)
    s.add((f"box {{ <-3.0, {s.y0 - 0.15:g}, -2.5>, <3.0, {s.y0 - 0.01:g}, 3.0> }}", matte([0.2, 0.18, 0.15])))
    s.ground(lawn([0.18, 0.20, 0.11], [0.24, 0.22, 0.14]), depth=0.15)
    post = speckled([0.3, 0.27, 0.22], 0.05)
    for x in (-2.2, 2.2):
        for z in (-2.0, 2.4):
            s.block(x - 0.05, z - 0.05, x + 0.05, z + 0.05, 2.4, post)
    for k in range(17):   # slats above the viewpoint
        z = -2.1 + 0.3 * k
        s.add((f"box {{ <-2.4, {s.y0 + 2.4:g}, {z:g}>, <2.4, {s.y0 + 2.5:g}, {z + 0.06:g}> }}", post))
    for x in (-2.2, 2.2):
        s.add((f"box {{ <{x - 0.06:g}, {s.y0 + 2.3:g}, -2.2>, <{x + 0.06:g}, {s.y0 + 2.4:g}, 2.6> }}", post))
    s.pole(0.38, -0.28, 0.02, 2.2, matte([0.55, 0.55, 0.55], finish="F_Matte specular 0.5"), base_r=0.22,
           base_tex=matte(0.05))
    s.add((f"cone {{ <0.38, {s.y0 + 1.9:g}, -0.28>, 1.2, <0.38, {s.y0 + 2.25:g}, -0.28>, 0.05 }}",
           matte([0.5, 0.45, 0.35])))
    s.cyl(-2.4, 1.8, 0.3, 0.6, matte([0.35, 0.15, 0.08]))
    s.cyl(2.5, -1.8, 0.25, 0.5, matte([0.22, 0.2, 0.18]))
    s.block(1.2, 1.6, 1.9, 2.2, 0.9, matte(0.05, finish="F_Matte specular 0.5"))
    s.block(-2.0, -2.4, -0.8, -1.8, 0.4, wood([0.24, 0.21, 0.17], [0.28, 0.25, 0.2], 0.12, 2.4, 0.006))
    s.mast()
    s.start, s.goal = [-1.2, 0.6], [1.5, -1.5]
    s.probe_floor(-1.0, -0.6)
    s.probe_floor(1.2, 0.8)
    s.probe_floor(-4.0, 0.0, label=0)
    s.probe(1.5, 0.5, 1.6)
    s.covers = ["wood_planks", "sun_shadows", "long_hard_shadow", "similar_colour_non_floor", "thin_struts_near_robot",
                "drop_off"]
    s.post = dict(noise=(3.0, 16))
    return s


def factory_agv_body():
    s = Scene("factory_agv_body", "evaluation",
              "an AGV in a factory: an elongated orange chassis with black bumpers, a lidar, mast and cables; "
              "green-grey epoxy with yellow lanes under high-bay lamps, machines of the epoxy's colour, "
              "guard-rail posts beside the robot",
              parabolic(latus=0.045, s=12000.0, rim_px=292.0), 0.9)
    s.ambient, s.diffuse = 0.05, 0.85
    epoxy = texture(f"pigment {{ bozo scale 3 pigment_map {{ [0.2 {granite([0.16, 0.2, 0.18], [0.19, 0.23, 0.21], 0.05)}] "
                    f"[0.8 {granite([0.13, 0.17, 0.15], [0.16, 0.2, 0.18], 0.05)}] }} }}",
                    None, "F_Matte specular 0.5 roughness 0.01")
    s.floor(-7.0, -7.0, 7.0, 7.0, epoxy)
    yellow = paint([0.48, 0.36, 0.02])
    for x0 in (-1.6, 1.5):
        s.marking(x0, -7.0, x0 + 0.1, 7.0, yellow)
    for z0 in (-3.6, 3.5):
        s.marking(-7.0, z0, 7.0, z0 + 0.1, yellow)
    s.marking(-6.0, -1.0, -2.2, 1.0, paint([0.05, 0.18, 0.09]))
    s.ground(matte(0.1))
    room(s, -7.0, -7.0, 7.0, 7.0, 7.0, speckled([0.35, 0.35, 0.33], 0.04))
    ceiling(s, -7.2, -7.2, 7.2, 7.2, 7.0, matte(0.05))
    lamps = [(0.0, -0.5), (0.0, 5.0), (0.0, -5.5), (4.5, 0.0), (-4.5, 0.0)]
    glowing_lamps(s, lamps, 6.2, 0.35, disc=True)
    s.lights = [point_light(x, s.y0 + 6.1, z, 1.3, fade=(2.5, 2)) for x, z in lamps]
    s.lights.append(point_light(0, s.y0 + 4.0, 0, 0.05, shadowless=True))
    # the AGV
    orange = matte([0.5, 0.17, 0.02], finish="F_Matte specular 0.4 roughness 0.02")
    rubber = matte(0.03)
    s.block(-0.32, -0.56, 0.32, 0.56, 0.38, orange, role="body", base=0.25)
    s.block(-0.30, -0.54, 0.30, 0.54, 0.25, matte(0.06), role="body", base=0.02)
    s.body_footprints.append(["box", -0.30, -0.54, 0.30, 0.54])
    for z0 in (-0.62, 0.56):
        s.block(-0.34, z0, 0.34, z0 + 0.06, 0.2, rubber, role="body", base=0.05)
    s.cyl(0.22, 0.45, 0.05, 0.48, matte(0.04, finish="F_Matte specular 0.5"), role="body", base=0.38)
    s.block(-0.2, -0.45, 0.2, -0.2, 0.5, matte([0.1, 0.1, 0.11]), role="body", base=0.38)
    s.camera_head(housing_r=0.03, mast_r=0.022, mast_bottom=0.38)
    top = s.mirror["camera_y"] - 0.06
    s.cable([(0.0, top + 0.02, 0.0), (0.027, top, 0.0), (0.06, top - 0.25, 0.08), (0.15, s.y0 + 0.45, 0.3),
             (0.2, s.y0 + 0.49, 0.42), (0.22, s.y0 + 0.5, 0.45)], 0.006, [0.02, 0.02, 0.02])
    s.cable([(0.0, top + 0.02, 0.0), (-0.027, top, 0.0), (-0.05, top - 0.3, -0.05), (-0.1, s.y0 + 0.52, -0.22),
             (-0.12, s.y0 + 0.5, -0.3), (-0.14, s.y0 + 0.5, -0.35)], 0.005, [0.4, 0.05, 0.03])
    # the factory
    for z in (-1.2, -0.6, 0.0, 0.6, 1.2):
        s.pole(0.62, z, 0.03, 1.05, matte([0.5, 0.38, 0.02], finish="F_Matte specular 0.3"))
    s.add((f"box {{ <0.6, {s.y0 + 1.0:g}, -1.25>, <0.64, {s.y0 + 1.06:g}, 1.25> }}", matte([0.5, 0.38, 0.02])))
    machine = speckled([0.17, 0.21, 0.19], 0.04)
    s.block(2.0, -3.0, 4.0, -1.0, 1.8, machine)
    s.block(2.2, 1.0, 3.6, 2.6, 1.4, machine)
    s.block(-5.0, 2.0, -3.0, 3.0, 2.0, speckled([0.3, 0.3, 0.31], 0.03))
    s.block(-2.2, -5.5, -1.2, -4.5, 1.0, speckled([0.16, 0.19, 0.17], 0.05))
    s.start, s.goal = [-0.9, 0.8], [-3.5, 1.5]
    s.probe_floor(-1.0, -1.5)
    s.probe_floor(2.5, 0.3)
    s.probe(0.0, 0.38, -0.1, body=255)
    s.probe(3.0, 1.0, -1.0)
    s.covers = ["robot_body_elongated", "mast_cables_struts", "floor_changes_with_distance", "low_contrast_obstacles",
                "similar_colour_non_floor", "thin_struts_near_robot", "painted_lanes"]
    s.post = dict(noise=(3.0, 18), jpeg=78)
    return s


def tabletop_felt_grey():
    s = Scene("tabletop_felt_grey", "evaluation",
              "a table-top robot with a laser rig on grey felt, stones and books of the felt's grey, the table's "
              "edge over a grey concrete floor; grey camera",
              parabolic(latus=0.025, s=19000.0, rim_px=280.0), 0.25)
    s.ambient, s.diffuse = 0.08, 0.8
    felt = texture("pigment { granite scale 0.01 color_map { [0 rgb <0.17, 0.17, 0.18>] [1 rgb <0.24, 0.24, 0.25>] } }",
                   "bumps 0.8 scale 0.0015")
    s.floor(-0.9, -0.6, 0.9, 0.6, felt)
    s.add((f"box {{ <-0.9, {s.y0 - 0.73:g}, -0.6>, <0.9, {s.y0 - 0.011:g}, 0.6> }}", matte([0.2, 0.2, 0.2])))
    s.ground(concrete([0.2, 0.2, 0.19]), depth=0.73)
    room(s, -3.0, -2.5, 3.0, 2.5, 2.5 - 0.73, speckled([0.5, 0.5, 0.48], 0.03))
    s.lights = [area_light(0.3, s.y0 + 1.5, -0.3, 0.55, 0.6, 0.6, 5, 5), point_light(-0.6, s.y0 + 0.5, 0.5, 0.25),
                point_light(0, s.y0 + 1.5, 0, 0.08, shadowless=True)]
    dark = matte([0.07, 0.07, 0.08], finish="F_Matte specular 0.3")
    s.block(-0.05, -0.1, 0.05, 0.1, 0.055, dark, role="body", base=0.02)
    s.wheels(((-0.065, -0.053), (0.053, 0.065)), (-0.06, 0.06), 0.022, 0.02)
    s.block(-0.09, 0.085, 0.09, 0.1, 0.1, matte([0.5, 0.5, 0.52]), role="body", base=0.085)   # laser rig bar
    for x0 in (-0.09, 0.075):
        s.block(x0, 0.085, x0 + 0.015, 0.1, 0.085, matte([0.5, 0.5, 0.52]), role="body", base=0.055)
    s.camera_head(housing_r=0.01, housing_len=0.035, mast_r=0.006, mast_bottom=0.055, struts=0)
    top = s.mirror["camera_y"] - 0.035
    s.cable([(0.0, top + 0.01, 0.0), (0.008, top, 0.0), (0.02, top - 0.03, -0.02), (0.03, s.y0 + 0.07, -0.06),
             (0.035, s.y0 + 0.06, -0.08), (0.04, s.y0 + 0.056, -0.09)], 0.0015, [0.3, 0.3, 0.3])
    stone = matte([0.2, 0.2, 0.2], "bumps 0.3 scale 0.01")
    s.block(0.15, -0.12, 0.21, -0.06, 0.04, stone)
    s.cyl(-0.2, 0.1, 0.04, 0.05, stone)
    s.block(-0.35, -0.3, -0.15, -0.15, 0.03, matte([0.23, 0.23, 0.24]))
    s.block(0.3, 0.2, 0.5, 0.35, 0.06, matte([0.15, 0.15, 0.16]))
    s.cyl(0.45, -0.3, 0.04, 0.09, matte([0.6, 0.6, 0.6]))
    s.start, s.goal = [-0.18, -0.05], [0.25, 0.1]
    s.probe_floor(0.25, -0.2)
    s.probe_floor(-0.6, 0.3)
    s.probe(0.0, 0.055, -0.05, body=255)
    s.probe(0.4, 0.06, 0.27)
    s.covers = ["robot_body_elongated", "mast_cables_struts", "carpet", "similar_colour_non_floor",
                "low_contrast_obstacles", "drop_off"]
    s.post = dict(vignetting=1.6 * 280.0, grey=True, noise=(4.0, 20))
    return s


SCENES = [office_doorway_tiles, street_sun_parabolic, rover_workshop_planks, lobby_glossy_grey,
          warehouse_1280_hyperbolic, corridor_crop_carpet, park_path_sun, tabletop_mat_body,
          apartment_doorway_parabolic, parking_sun_hyperbolic, vehicle_body_road, atrium_glossy_1280,
          hotel_corridor_crop, garden_deck_parabolic, factory_agv_body, tabletop_felt_grey]



# --- driver ----------------------------------------------------------------

def folder(s):
    return os.path.join(HERE, s.set)


def povray(s, suffix, antialias, source=None, extra=()):
    """Renders NAME{suffix}.pov (or `source`, a POV-Ray text, through a
    temporary file) single-threaded; returns the BGR image."""
    W, H = s.render_size
    out = f".{s.name}{suffix}.render.png"
    pov = f"{s.name}{suffix}.pov"
    if source is not None:
        pov = f".{s.name}{suffix}.pov"
        with open(os.path.join(folder(s), pov), "w") as f:
            f.write(source)
    # -MB (no bounding hierarchy) as render.py renders.
    args = ["povray", f"+I{pov}", f"+O{out}", f"+W{W}", f"+H{H}", "+FN", "-D", "-V", "+Q9", "-MB", "+WT1", *extra]
    args += ["+A0.1", "+AM2", "+R3"] if antialias else ["-A"]
    try:
        r = subprocess.run(args, cwd=folder(s), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            raise SystemExit(f"render_sets.py: povray failed on {s.name}{suffix}.pov:\n{r.stderr[-2000:]}")
        img = cv2.imread(os.path.join(folder(s), out), cv2.IMREAD_UNCHANGED)
    finally:
        for temporary in [out] + ([pov] if source is not None else []):
            if os.path.exists(os.path.join(folder(s), temporary)):
                os.remove(os.path.join(folder(s), temporary))
    if img is None or img.shape[:2] != (H, W):
        raise SystemExit(f"render_sets.py: povray wrote no {W}x{H} image for {s.name}{suffix}")
    return img[..., :3] if img.ndim == 3 else img


PNG = [cv2.IMWRITE_PNG_COMPRESSION, 9]


def write_sources(s):
    os.makedirs(folder(s), exist_ok=True)
    files = {s.name + ".pov": s.pov("colour"), s.name + "_label.pov": s.pov("label"),
             s.name + ".yaml": calibration_yaml(s), s.name + ".json": json.dumps(description(s), indent=2) + "\n"}
    if s.has_body:
        files[s.name + "_body.pov"] = s.pov("body")
    for name, text in files.items():
        with open(os.path.join(folder(s), name), "w") as f:
            f.write(text)


def crop(s, img):
    if not s.crop:
        return img
    x0, y0 = s.crop
    return img[y0:y0 + s.H, x0:x0 + s.W]


def render_scene(s):
    t0 = time.monotonic()
    colour = povray(s, "", True)
    t1 = time.monotonic()
    full_label = flat_mask(povray(s, "_label", False), s.name + "_label")
    full_body = flat_mask(povray(s, "_body", False), s.name + "_body") if s.has_body else None
    t2 = time.monotonic()
    label = crop(s, full_label).copy()
    body = crop(s, full_body).copy() if s.has_body else None
    frame = postprocess(s, colour)
    try:
        report = check_scene(s, label, body, full_label)
    except SystemExit:
        # Leave the renders for a look, outside the repository.
        import tempfile
        debug = os.path.join(tempfile.gettempdir(), "render_sets_" + s.name)
        cv2.imwrite(debug + ".png", frame)
        cv2.imwrite(debug + "_label.png", label)
        if body is not None:
            cv2.imwrite(debug + "_body.png", body)
        print(f"render_sets.py: the failed renders are in {debug}*.png", file=sys.stderr)
        raise
    params = [cv2.IMWRITE_JPEG_QUALITY, s.post["jpeg"]] if "jpeg" in s.post else PNG
    cv2.imwrite(os.path.join(folder(s), image_name(s)), frame, params)
    cv2.imwrite(os.path.join(folder(s), s.name + "_label.png"), label, PNG)
    if s.has_body:
        cv2.imwrite(os.path.join(folder(s), s.name + "_body.png"), body, PNG)
    report.update(colour_s=round(t1 - t0, 1), flat_s=round(t2 - t1, 1))
    return report


def check_files(s):
    """The self-checks on the files already written."""
    label = flat_mask(cv2.imread(os.path.join(folder(s), s.name + "_label.png"), cv2.IMREAD_UNCHANGED), s.name)
    body = None
    if s.has_body:
        body = flat_mask(cv2.imread(os.path.join(folder(s), s.name + "_body.png"), cv2.IMREAD_UNCHANGED), s.name)
    full = None
    if s.crop:
        full = flat_mask(povray(s, "_label", False), s.name + "_label")
    return check_scene(s, label, body, full)


def stats(s):
    """Free share of the mirror domain, from the label on disk."""
    c = calibration(s)
    label = cv2.imread(os.path.join(folder(s), s.name + "_label.png"), cv2.IMREAD_GRAYSCALE)
    dom = domain_mask(c)
    return np.count_nonzero((label > 127) & dom) / np.count_nonzero(dom)


SAMPLE_COVERS = {
    "corridor_indoor_hyperbolic": ["hyperbolic", "size_800x600"],
    "crossroads_outdoor_parabolic": ["parabolic", "size_800x600"],
    "obstacles_indoor_parabolic": ["parabolic", "size_800x600"],
    "obstacles_outdoor_hyperbolic": ["hyperbolic", "size_800x600"],
}


def manifest(scenes):
    entries = []
    for name, cov in SAMPLE_COVERS.items():
        with open(os.path.join(HERE, name + ".json")) as f:
            d = json.load(f)
        entries.append(dict(name=name, set="tuning", mirror=d["mirror"], size=[samples.W, samples.H],
                            image=name + ".png", label=name + "_label.png", calibration=name + ".yaml",
                            description=name + ".json", covers=cov,
                            note="a bundled sample of render.py (the current defaults were tuned on it)"))
    for s in scenes:
        e = dict(name=s.name, set=s.set, mirror=s.mirror["kind"], size=[s.W, s.H],
                 image=f"{s.set}/{image_name(s)}", label=f"{s.set}/{s.name}_label.png",
                 calibration=f"{s.set}/{s.name}.yaml", description=f"{s.set}/{s.name}.json", covers=covers(s))
        if s.has_body:
            e["body"] = f"{s.set}/{s.name}_body.png"
        entries.append(e)
    doc = dict(note="Free-space scenes with exact labels. Tune on 'tuning' only; 'evaluation' is held back "
                    "for judging. Paths are relative to this file.", scenes=entries)
    with open(os.path.join(HERE, "sets.json"), "w") as f:
        f.write(json.dumps(doc, indent=2) + "\n")


def table(scenes):
    rows = ["| scene | set | mirror | size | covers | free share |", "|---|---|---|---|---|---|"]
    for name, cov in SAMPLE_COVERS.items():
        with open(os.path.join(HERE, name + ".json")) as f:
            d = json.load(f)
        label = cv2.imread(os.path.join(HERE, name + "_label.png"), cv2.IMREAD_GRAYSCALE)
        cal = {}
        with open(os.path.join(HERE, name + ".yaml")) as f:
            for line in f:
                k, _, v = line.partition(":")
                if k in ("cx", "cy", "blind_radius", "rim_radius"):
                    cal[k] = float(v)
        dom = domain_mask(dict(W=samples.W, H=samples.H, cx=cal["cx"], cy=cal["cy"], blind=cal["blind_radius"],
                               rim=cal["rim_radius"]))
        share = np.count_nonzero((label > 127) & dom) / np.count_nonzero(dom)
        rows.append(f"| `{name}` | tuning (sample) | {d['mirror']} | {samples.W}x{samples.H} | "
                    f"render.py's plain shadowless sample | {share:.2f} |")
    for s in scenes:
        cov = [c for c in covers(s) if c not in (s.mirror["kind"], f"size_{s.W}x{s.H}")]
        rows.append(f"| `{s.set}/{s.name}` | {s.set} | {s.mirror['kind']} | {s.W}x{s.H} | {', '.join(cov)} | "
                    f"{stats(s):.2f} |")
    rows.append("")
    rows += [f"* `{s.name}`: {s.title}; {s.mirror['note']}, the viewpoint {s.h:g} m above the floor."
             for s in scenes]
    return "\n".join(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", help="this scene only")
    ap.add_argument("--no-render", action="store_true", help="write the sources, do not render")
    ap.add_argument("--check-only", action="store_true", help="check the files already rendered")
    ap.add_argument("--table", action="store_true", help="print the README's table of every scene")
    args = ap.parse_args()
    check_mirrors_match_samples()
    scenes = [make() for make in SCENES]
    names = [s.name for s in scenes]
    if len(set(names)) != len(names):
        raise SystemExit("render_sets.py: two scenes share a name")
    if args.table:
        print(table(scenes))
        return
    todo = [s for s in scenes if not args.only or s.name == args.only]
    if not todo:
        raise SystemExit(f"render_sets.py: no scene {args.only}; scenes: {', '.join(names)}")
    for s in todo:
        if not args.check_only:
            write_sources(s)
        if args.no_render:
            continue
        print(f"{'checking' if args.check_only else 'rendering'} {s.set}/{s.name} ...", file=sys.stderr, flush=True)
        report = check_files(s) if args.check_only else render_scene(s)
        print(f"  {s.name}: " + ", ".join(f"{k} {v}" for k, v in report.items()), file=sys.stderr, flush=True)
    if not args.only and not args.check_only:
        manifest(scenes)


if __name__ == "__main__":
    main()
