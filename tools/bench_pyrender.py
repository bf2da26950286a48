#!/usr/bin/env python3
"""Label + depth images with pyrender for the frames of `vklabel bench render`, for comparison.

    vklabel bench render --pyrender PYTHON             # runs this script on the same poses, same run
    vklabel bench render --export-poses scene.json     # or by hand: the scene (meshes, object and camera poses)
    python3 tools/bench_pyrender.py scene.json [--platform egl|osmesa] [--frames N]

pyrender (pip install pyrender) renders headless through EGL (Mesa's llvmpipe without a GPU)
or OSMesa (Debian libosmesa6). One render per frame gives the label image (segmentation colours:
class id, instance id) and the depth of the nearest surface: what vklabel's labels + depth mode
produces (its full BOP mode also gives per-object masks and BOP statistics). Prints frames/s.
"""
import argparse
import json
import os
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene", help="JSON written by vklabel bench render --export-poses")
    ap.add_argument("--platform", default=os.environ.get("PYOPENGL_PLATFORM", "egl"), choices=["egl", "osmesa"])
    ap.add_argument("--frames", type=int, default=0, help="render only the first N frames (0 = all)")
    args = ap.parse_args()
    os.environ["PYOPENGL_PLATFORM"] = args.platform  # must be set before OpenGL is imported

    import numpy as np
    import pyrender
    import trimesh

    with open(args.scene) as f:
        s = json.load(f)
    scene = pyrender.Scene(bg_color=[0, 0, 0, 0], ambient_light=[1, 1, 1])
    seg_colors = {}
    triangles = 0
    for o in s["objects"]:
        tm = trimesh.load(o["mesh"], force="mesh", process=False)
        triangles += len(tm.faces)
        node = scene.add(pyrender.Mesh.from_trimesh(tm), pose=np.array(o["T_world_object"]).reshape(4, 4))
        seg_colors[node] = np.array([o["class_id"], o["instance_id"], 0], dtype=np.uint8)
    camera = pyrender.IntrinsicsCamera(s["fx"], s["fy"], s["cx"], s["cy"], znear=0.01, zfar=20.0)
    cam_node = scene.add(camera, pose=np.eye(4))
    renderer = pyrender.OffscreenRenderer(s["width"], s["height"])
    # Our camera frame is OpenCV's (x right, y down, z forward); OpenGL's looks down -z with y up.
    cv_to_gl = np.diag([1.0, -1.0, -1.0, 1.0])
    poses = [np.array(T).reshape(4, 4) @ cv_to_gl for T in s["T_world_camera"]]
    if args.frames > 0:
        poses = poses[: args.frames]

    def render(T):
        scene.set_pose(cam_node, T)
        return renderer.render(scene, flags=pyrender.RenderFlags.SEG, seg_node_map=seg_colors)

    render(poses[0])  # warm-up: context, shader compilation, buffer uploads
    t0 = time.perf_counter()
    for T in poses:
        labels, depth = render(T)
    dt = time.perf_counter() - t0
    from OpenGL import GL  # the context of the last render is still current

    device = GL.glGetString(GL.GL_RENDERER).decode()
    renderer.delete()
    print("pyrender %s, PYOPENGL_PLATFORM=%s, OpenGL renderer: %s" % (pyrender.__version__, args.platform, device))
    print("last frame: %.1f %% of pixels labelled, depth %.3f..%.3f m" %
          (100.0 * (labels[..., 1] > 0).mean(), depth[depth > 0].min(), depth.max()))
    print("scene: %d objects (%d triangles), %d frames at %dx%d" % (len(s["objects"]), triangles, len(poses),
                                                                   s["width"], s["height"]))
    print("label + depth: %.1f frames/s (%.1f ms/frame)" % (len(poses) / dt, 1000.0 * dt / len(poses)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
