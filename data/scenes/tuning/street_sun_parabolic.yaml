%YAML:1.0
---
# a street in low sun: buildings shade most of the asphalt with a long straight shadow edge, a lamp post's shadow crosses the road, dashed lines and a zebra crossing, a grey van and raised grey pavements; paraboloid 4p = 0.05 m, orthographic camera 10000 px/m.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.7 m above the floor.
model: unified
mirror: parabolic
image_width: 800
image_height: 600
xi: 1
fx: 250
fy: 250
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 57.9092
rim_radius: 285.0
floor_height: 0.7
