model: unified
image_width: 800
image_height: 600
xi: 0.9
fx: 200
fy: 200
cx: 399.5
cy: 299.5
skew: 0
blind_radius: 48
rim_radius: 287
distortion: [-1000, 0, 0, 0]
