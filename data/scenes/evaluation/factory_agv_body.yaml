%YAML:1.0
---
# an AGV in a factory: an elongated orange chassis with black bumpers, a lidar, mast and cables; green-grey epoxy with yellow lanes under high-bay lamps, machines of the epoxy's colour, guard-rail posts beside the robot; paraboloid 4p = 0.045 m, orthographic camera 12000 px/m.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.9 m above the floor.
model: unified
mirror: parabolic
image_width: 800
image_height: 600
xi: 1
fx: 270
fy: 270
cx: 399.5
cy: 299.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 37.9317
rim_radius: 292.0
floor_height: 0.9
body_mask: factory_agv_body_body.png
