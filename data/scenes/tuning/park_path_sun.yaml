%YAML:1.0
---
# a park: sand-coloured paving with light joints through a dry lawn of nearly its colour, trees casting sun shadows across the path, a person standing by the robot, a bench and a bin; hyperboloid d = 0.1 m, 4p = 0.106667 m, pinhole f = 420 px at its outer focus.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.7 m above the floor.
model: unified
mirror: hyperbolic
image_width: 800
image_height: 600
xi: 0.88235294117647056
fx: 197.64705882352945
fy: 197.64705882352945
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 52.7475
rim_radius: 287.0
floor_height: 0.7
