%YAML:1.0
---
# a table-top robot on a green cutting mat with grid lines: an elongated chassis with a laser rig, mast, cables; blocks, one of the mat's green; the table's edge over a green-grey floor; paraboloid 4p = 0.03 m, orthographic camera 16000 px/m.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.3 m above the floor.
model: unified
mirror: parabolic
image_width: 800
image_height: 600
xi: 1
fx: 240
fy: 240
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 15.5968
rim_radius: 280.0
floor_height: 0.3
body_mask: tabletop_mat_body_body.png
