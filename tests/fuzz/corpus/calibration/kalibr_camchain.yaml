cam0:
  cam_overlaps: []
  camera_model: omni
  distortion_coeffs: [-0.0373, 0.00524, 0.000184, -0.000412]
  distortion_model: radtan
  intrinsics: [0.9281, 461.27, 460.81, 367.53, 247.71]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
cam1:
  T_cn_cnm1:
  - [0.9999, 0.0012, -0.0103, -0.1101]
  - [-0.0012, 1.0, 0.0007, 0.0002]
  - [0.0103, -0.0007, 0.9999, 0.0003]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: omni
  distortion_coeffs: [-0.0401, 0.0061, 0.0002, -0.0003]
  distortion_model: radtan
  intrinsics: [0.9310, 462.1, 461.6, 370.2, 245.9]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
