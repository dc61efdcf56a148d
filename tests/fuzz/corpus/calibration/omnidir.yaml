%YAML:1.0
---
calibration_time: "Mon 14 Dec 2026 10:00:00 UTC"
nFrames: 12
image_width: 1280
image_height: 960
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 7.6503e+02, 1.2, 6.4112e+02, 0., 7.6391e+02, 4.8215e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 4
   dt: d
   data: [ -0.2314, 0.0412, 1.2e-04, -3.4e-04 ]
xi: 1.2743
used_imgs:
   - "img0.png"
   - "img1.png"
rms: 0.31
