"""vklabel from Python: scenes, the label renderer into arrays, exported datasets, the jobs.

Thin over the C++ library (docs/python.md): ``vklabel._core`` holds the device, scenes as
``vklabel render`` loads them, the label renderer and the label job; ``vklabel._jobs`` the fuse
and mesh jobs. Arrays are numpy arrays when numpy is installed, else ``vklabel.Array`` buffers
(``memoryview(a)`` reads them).
"""
from vklabel._core import Array, Device, Error, empty
from vklabel.dataset import BopDataset, LabelFusionDataset
from vklabel.jobs import fuse, mesh, render_labels
from vklabel.renderer import Renderer
from vklabel.scene import Scene, load_scene

__all__ = ["Array", "BopDataset", "Device", "Error", "LabelFusionDataset", "Renderer", "Scene", "empty",
           "fuse", "load_scene", "mesh", "render_labels"]
