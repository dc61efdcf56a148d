# Merge keys from a list of mappings: the first that gives a field wins.
a: &a {fx: 200, fy: 200}
b: &b {fx: 300, cx: 399.5}
model: unified
<<: [*a, *b]
image_width: 800
image_height: 600
xi: 0.9
cy: 299.5
