%YAML:1.0
---
# Tags: !!str makes a string, !!float a number; OpenCV's matrix tag, and a
# local one, are names only.
model: !!str unified
image_width: !!int 800
image_height: 600
xi: !!float 0.9
fx: !custom 200
fy: 200
cx: 399.5
cy: 299.5
distortion: !!opencv-matrix
  rows: 1
  cols: 4
  dt: d
  data: [0., 0., 0., 0.]
floor_height: !!str 0.7
