%YAML:1.0
---
# an atrium at 1280x1024, grey camera: polished black granite with light joints mirroring white walls, columns and lit windows; black planters and benches on the black floor; a sign on a thin pole by the robot; hyperboloid d = 0.09 m, 4p = 0.08 m, pinhole f = 760 px at its outer focus.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.8 m above the floor.
model: unified
mirror: hyperbolic
image_width: 1280
image_height: 1024
xi: 0.91381154862025715
fx: 308.66523420062026
fy: 308.66523420062026
cx: 639.5
cy: 511.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 79.3391
rim_radius: 495.0
floor_height: 0.8
