from ._catageo import *
from ._catageo import __version__ as __version__
