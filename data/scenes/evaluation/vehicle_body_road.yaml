%YAML:1.0
---
# a mirror on a car's roof on a country road: roof, roof-rack bars and rails, bonnet and wing mirrors seen around the blind spot, road seen between the rack's bars, trees' sun shadows; hyperboloid d = 0.1 m, 4p = 0.106667 m, pinhole f = 420 px at its outer focus.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 1.55 m above the floor.
model: unified
mirror: hyperbolic
image_width: 800
image_height: 600
xi: 0.88235294117647056
fx: 197.64705882352945
fy: 197.64705882352945
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 37.4467
rim_radius: 287.0
floor_height: 1.55
body_mask: vehicle_body_road_body.png
