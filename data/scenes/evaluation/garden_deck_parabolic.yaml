%YAML:1.0
---
# a weathered wooden deck in a dry lawn of nearly its grey, pergola slats striping it with sun shadows, a parasol's thin pole right by the robot, planters and a barbecue; paraboloid 4p = 0.05 m, orthographic camera 10000 px/m.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.7 m above the floor.
model: unified
mirror: parabolic
image_width: 800
image_height: 600
xi: 1
fx: 250
fy: 250
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 57.9092
rim_radius: 285.0
floor_height: 0.7
