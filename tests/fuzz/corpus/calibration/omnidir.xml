<?xml version="1.0"?>
<opencv_storage>
<image_width>1280</image_width>
<image_height>960</image_height>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    7.6503e+02 1.2 6.4112e+02 0. 7.6391e+02 4.8215e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>1</rows>
  <cols>4</cols>
  <dt>d</dt>
  <data>
    -0.2314 0.0412 1.2e-04 -3.4e-04</data></distortion_coefficients>
<xi>1.2743</xi>
<rms>0.31</rms>
</opencv_storage>
