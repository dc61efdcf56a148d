<?xml version="1.0"?>
<opencv_storage>
<image_width>800</image_width>
<image_height>600</image_height>
<xi>0.9</xi>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows><cols>3</cols><dt>d</dt>
  <data>200. 0. 399.5 0. 200. 299.5 0. 0. 1.</data></camera_matrix>
<xi>1.1</xi>
</opencv_storage>
