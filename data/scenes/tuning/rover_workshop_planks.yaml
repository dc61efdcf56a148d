%YAML:1.0
---
# a rover in a workshop on oak planks: an elongated chassis with a front bumper frame, a mast, cables and mirror struts; a person next to it; a workbench of the floor's wood; hyperboloid d = 0.08 m, 4p = 0.07 m, pinhole f = 520 px at its outer focus.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.75 m above the floor.
model: unified
mirror: hyperbolic
image_width: 800
image_height: 600
xi: 0.91615733490218909
fx: 208.42579369024804
fy: 208.42579369024804
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 40.7314
rim_radius: 285.0
floor_height: 0.75
body_mask: rover_workshop_planks_body.png
