%YAML:1.0
---
# a hotel corridor with a patterned red carpet between walls of nearly its red, a doorway into a bathroom with white tiles and dark grout, a luggage trolley and a housekeeping cart; the mirror circle cut by the frame's right and bottom edges; hyperboloid d = 0.1 m, 4p = 0.106667 m, pinhole f = 420 px at its outer focus.
# Derived from the mirror geometry by render_sets.py; the viewpoint is 0.7 m above the floor.
# Rendered at 1200x1000 (principal point (599.5, 499.5)) and cropped to the 800x600 window at (60, 150):
# cx = 599.5 - 60, cy = 499.5 - 150; the mirror circle is cut by the frame.
model: unified
mirror: hyperbolic
image_width: 800
image_height: 600
xi: 0.88235294117647056
fx: 197.64705882352945
fy: 197.64705882352945
cx: 539.5
cy: 349.5
skew: 0.
distortion: [ 0., 0., 0., 0. ]
blind_radius: 52.7475
rim_radius: 287.0
floor_height: 0.7
