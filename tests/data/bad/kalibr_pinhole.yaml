cam0:
  cam_overlaps: []
  camera_model: pinhole
  distortion_coeffs: [-0.0373, 0.00524, 0.000184, -0.000412]
  distortion_model: radtan
  intrinsics: [0.9281, 461.27, 460.81, 367.53, 247.71]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
