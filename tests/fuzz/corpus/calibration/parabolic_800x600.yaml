%YAML:1.0
---
# 800x600 parabolic catadioptric camera: a paraboloid mirror with latus
# rectum 4p = 0.05 m seen by an orthographic camera of 10000 px/m:
# xi = 1, gamma = 2 p s = 250 px. The viewpoint is 0.70 m above the floor.
model: unified
mirror: parabolic
image_width: 800
image_height: 600
xi: 1.
fx: 250.
fy: 250.
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 56.
rim_radius: 285.
floor_height: 0.70
