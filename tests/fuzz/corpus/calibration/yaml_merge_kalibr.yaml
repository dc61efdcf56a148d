# Kalibr: the second camera merges the first's fields and overrides two.
cam0: &c0
  camera_model: omni
  distortion_model: radtan
  distortion_coeffs: &d [0.01, 0, 0, 0]
  intrinsics: [0.9, 200, 200, 399.5, 299.5]
  resolution: [800, 600]
cam1:
  <<: *c0
  intrinsics: [0.8, 210, 210, 400.5, 300.5]
  distortion_coeffs: *d
