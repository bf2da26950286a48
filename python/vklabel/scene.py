"""A scene folder (docs/scene.md) as ``vklabel render`` loads it: the same files, checks and errors."""
import os
import warnings

from vklabel import _core
from vklabel._arrays import asarray


class Scene:
    """scene.yaml, the log and camera, trajectory.txt matched to log frames, objects.yaml, the
    object library and every mesh, loaded and checked once.

    ``T_world_camera`` is (N, 4, 4) float64 for the N log frames with a pose, whose log indices are
    ``frames``; metres, camera x right, y down, z forward."""

    def __init__(self, folder, warning=None):
        self._data = _core.load_scene(os.fspath(folder), warning if warning is not None else _warn)

    @property
    def folder(self):
        return self._data.folder

    @property
    def intrinsics(self):
        """dict: width, height, fx, fy, cx, cy (pixel centres at integer coordinates)."""
        return self._data.intrinsics

    @property
    def T_world_camera(self):
        return asarray(self._data.T_world_camera)

    @property
    def frames(self):
        return self._data.frames

    @property
    def timestamps(self):
        return self._data.timestamps

    @property
    def objects(self):
        """One dict per placed object, in render order: name, class_id, instance_id,
        T_world_object (4, 4), mesh_path."""
        objects = self._data.objects
        for o in objects:
            o["T_world_object"] = asarray(o["T_world_object"])
        return objects

    @property
    def log_path(self):
        return self._data.log_path

    def __len__(self):
        """Frames of the log."""
        return self._data.log_frames

    def read_frame(self, index):
        """Log frame `index`: dict with depth (H, W) float32 metres (0 = invalid), rgb (H, W, 3)
        uint8 when the log has colour, T_world_camera (4, 4) or None, index, timestamp."""
        frame = self._data.read_frame(index)
        for key in ("depth", "rgb", "T_world_camera"):
            if frame.get(key) is not None:
                frame[key] = asarray(frame[key])
        return frame


def load_scene(folder, warning=None):
    """Scene(folder); warning(text) is called for each warning (a camera from format defaults...),
    by default warnings.warn."""
    return Scene(folder, warning)


def _warn(text):
    warnings.warn(text, stacklevel=3)
