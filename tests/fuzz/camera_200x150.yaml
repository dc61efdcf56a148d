# The camera of data/scenes/obstacles_indoor_parabolic.yaml at a quarter of
# its size (pixel centres: c' = (c + 0.5) / 4 - 0.5): small images keep the
# image-path fuzzer at hundreds of runs a second.
model: unified
mirror: parabolic
image_width: 200
image_height: 150
xi: 1
fx: 62.5
fy: 62.5
cx: 99.5
cy: 74.5
blind_radius: 15.50425
rim_radius: 71.25
floor_height: 0.7
