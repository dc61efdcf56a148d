%YAML:1.0
---
# 800x600 hyperbolic catadioptric camera: a hyperboloid mirror with focal
# distance d = 0.10 m and latus rectum 4p = 0.32/3 m (xi = 15/17,
# psi = 23/17) seen by a pinhole of focal length 420 px at its outer focus:
# gamma = 420 (psi - xi) = 197.647 px. The viewpoint is 0.70 m above the floor.
model: unified
mirror: hyperbolic
image_width: 800
image_height: 600
xi: 0.88235294117647056
fx: 197.64705882352942
fy: 197.64705882352942
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 48.
rim_radius: 287.
floor_height: 0.70
