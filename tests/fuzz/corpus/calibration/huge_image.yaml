model: unified
image_width: 100000
image_height: 100000
xi: 0.9
fx: 200
fy: 200
cx: 399.5
cy: 299.5
