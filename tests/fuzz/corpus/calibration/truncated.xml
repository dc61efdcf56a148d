<?xml version="1.0"?>
<opencv_storage>
<xi>1.2