%YAML:1.0
---
# a table-top robot with a laser rig on grey felt, stones and books of the felt's grey, the table's edge over a grey concrete floor; grey camera; paraboloid 4p = 0.025 m, orthographic camera 19000 px/m.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.25 m above the floor.
model: unified
mirror: parabolic
image_width: 800
image_height: 600
xi: 1
fx: 237.5
fy: 237.5
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 13.3967
rim_radius: 280.0
floor_height: 0.25
body_mask: tabletop_felt_grey_body.png
