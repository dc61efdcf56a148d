<?xml version="1.0"?>
<opencv_storage>
<image_width>1280</image_width>
<image_height>960</image_height>
<distortion_coefficients type_id="opencv-matrix">
  <rows>1</rows>
  <cols>4</cols>
  <dt>d</dt>
  <data>
    -0.2314 0.0412 1.2e-04 -3.4e-04</data></distortion_coefficients>
<xi>1.2743</xi>
<rms>0.31</rms>
</opencv_storage>
