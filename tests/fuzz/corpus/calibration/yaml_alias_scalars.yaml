# Aliases of scalars and of a list, used for several fields.
model: unified
image_width: &w 800
image_height: 600
xi: 0.9
fx: &f 200
fy: *f
cx: 399.5
cy: 299.5
distortion: &zeros [0, 0, 0, 0]
rim_radius: *w
