%YAML:1.0
---
# a living room on walnut planks with a rug, a leather sofa and a bookshelf of the wood's colour, a person right next to the robot, and a doorway into a kitchen with slate tiles and light grout; paraboloid 4p = 0.06 m, orthographic camera 9000 px/m.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.65 m above the floor.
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
blind_radius: 62.3019
rim_radius: 292.0
floor_height: 0.65
