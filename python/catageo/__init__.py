# SPDX-License-Identifier: GPL-3.0-or-later
"""libcatageo from Python: geodesics, free space and safe paths in catadioptric images.

The unified sphere camera model of central catadioptric (mirror-based
omnidirectional) cameras, the Riemannian metrics it induces on the image,
colour free-space extraction by fast marching, anisotropic Kimmel-Sethian
fast marching on CGAL meshes and Riemannian Fast Marching Square planning
(Aziz et al., Image and Vision Computing 2020). Images, masks and points
are numpy arrays; see docs/python.md.

    import catageo
    camera = catageo.read_calibration("robot.yaml")
    free = catageo.free_space(catageo.read_image("frame.png"), camera)
    path = catageo.plan(free.mask, camera, start=(558.8, 190.9), goal=(213.0, 276.2))
    print(path.length_m, path.min_clearance_m)
"""

from ._catageo import *  # noqa: F401,F403
from ._catageo import __version__  # noqa: F401
from . import _catageo

__all__ = [name for name in dir(_catageo) if not name.startswith("_")]
del _catageo
