model: unified
image_width: 800
image_height: 600
xi: 0.9
fx: .inf
fy: 200
cx: 399.5
cy: 299.5
