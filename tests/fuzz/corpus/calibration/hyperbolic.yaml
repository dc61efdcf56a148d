%YAML:1.0
---
# 800x600 hyperbolic camera: d = 0.10 m, 4p = 0.32/3 m, pinhole f = 420 px.
model: unified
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
