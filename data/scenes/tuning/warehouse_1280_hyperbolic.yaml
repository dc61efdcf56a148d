%YAML:1.0
---
# a warehouse at 1280x1024: worn concrete with saw-cut joints, painted lanes and a green walkway, pools of light from high-bay lamps, racks, pallets and a pillar of the concrete's colour; hyperboloid d = 0.12 m, 4p = 0.09 m, pinhole f = 950 px at its outer focus.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.9 m above the floor.
model: unified
mirror: hyperbolic
image_width: 1280
image_height: 1024
xi: 0.93632917756904466
fx: 333.567269508972
fy: 333.567269508972
cx: 639.5
cy: 511.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 73.8167
rim_radius: 490.0
floor_height: 0.9
