<?xml version="1.0"?>
<calibration><xi>1</xi></calibration>
