%YAML:1.0
---
# an office corridor with carpet tiles, doorways into a room with beech planks and a kitchenette with tiles; the mirror circle cut by the frame's top and left edges; paraboloid 4p = 0.05 m, orthographic camera 10000 px/m.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.7 m above the floor.
# Rendered at 1100x800 (principal point (549.5, 399.5)) and cropped to the 800x600 window at (290, 150):
# cx = 549.5 - 290, cy = 399.5 - 150; the mirror circle is cut by the frame.
model: unified
mirror: parabolic
image_width: 800
image_height: 600
xi: 1
fx: 250
fy: 250
cx: 259.5
cy: 249.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 57.9092
rim_radius: 285.0
floor_height: 0.7
