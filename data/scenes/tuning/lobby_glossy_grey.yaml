%YAML:1.0
---
# a lobby with polished stone tiles and light grout reflecting walls, pillars and lamps, chrome stanchions next to the robot, seen by a grey camera; paraboloid 4p = 0.04 m, orthographic camera 13000 px/m.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.6 m above the floor.
model: unified
mirror: parabolic
image_width: 800
image_height: 600
xi: 1
fx: 260
fy: 260
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 60.1056
rim_radius: 290.0
floor_height: 0.6
