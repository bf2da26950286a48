"""What the tools' scripts share about a 7-Scenes-style folder (frame-NNNNNN.depth.png in
millimetres, frame-NNNNNN.pose.txt as T_world_camera): the depth camera's intrinsics as options
(7-Scenes' by default) and a depth image in metres."""
import numpy as np
import open3d as o3d


def add_camera_arguments(ap):
    ap.add_argument("--fx", type=float, default=585.0)
    ap.add_argument("--fy", type=float, default=585.0)
    ap.add_argument("--cx", type=float, default=320.0)
    ap.add_argument("--cy", type=float, default=240.0)


def read_depth_m(path):
    """Metres, 0 where there is no depth (7-Scenes writes 65535 there)."""
    d = np.asarray(o3d.io.read_image(path)).astype(np.float64)
    d[d >= 65535] = 0
    return d / 1000.0
