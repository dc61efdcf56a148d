%YAML:1.0
---
# a car park in a low evening sun: a hedge's and a lamp post's long shadows across the asphalt, bay lines and arrows, parked cars (one the asphalt's grey), low concrete wheel stops; hyperboloid d = 0.11 m, 4p = 0.12 m, pinhole f = 400 px at its outer focus.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.8 m above the floor.
model: unified
mirror: hyperbolic
image_width: 800
image_height: 600
xi: 0.87789557291438436
fx: 191.54085227222927
fy: 191.54085227222927
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 47.9458
rim_radius: 280.0
floor_height: 0.8
