%YAML:1.0
---
# an office with cream tiles and dark grout, walls and a desk of nearly the floor's colour, soft shadows from ceiling panels, and a doorway into a carpeted room; hyperboloid d = 0.1 m, 4p = 0.106667 m, pinhole f = 420 px at its outer focus.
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
