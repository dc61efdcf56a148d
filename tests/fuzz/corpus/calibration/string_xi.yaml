model: unified
image_width: 800
image_height: 600
xi: "wide"
fx: 200
fy: 200
cx: 399.5
cy: 299.5
