#!/usr/bin/env python3
"""A picture of a mesh with vertex colours (the docs' images), through Open3D's offscreen renderer.

    python3 tools/render_mesh_picture.py SCENE/mesh.ply out.png [--pose frame-000000.pose.txt] [--back 1.0]

The camera sits where the pose (a 4x4 camera-to-world matrix, x right, y down, z forward: a
7-Scenes pose file) puts it, moved --back metres backwards, and looks along its z axis; without a
pose it looks at the mesh's centre from its -z side. Lit by the vertex normals, coloured by the vertex colours.
"""
import argparse
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh")
    ap.add_argument("out")
    ap.add_argument("--pose", help="4x4 camera-to-world matrix (text, row-major)")
    ap.add_argument("--back", type=float, default=1.0, help="move the camera this far backwards (metres)")
    ap.add_argument("--size", default="800x600", help="image size WxH")
    args = ap.parse_args()

    import numpy as np
    import open3d as o3d
    import open3d.visualization.rendering as rendering

    mesh = o3d.io.read_triangle_mesh(args.mesh)
    if len(mesh.triangles) == 0:
        sys.exit("%s: no triangles" % args.mesh)
    w, h = (int(v) for v in args.size.split("x"))
    r = rendering.OffscreenRenderer(w, h)
    material = rendering.MaterialRecord()
    material.shader = "defaultLit"
    r.scene.add_geometry("mesh", mesh, material)
    r.scene.set_background([1, 1, 1, 1])
    centre = mesh.get_axis_aligned_bounding_box().get_center()
    if args.pose:
        T = np.loadtxt(args.pose).reshape(4, 4)
        eye = T[:3, 3] - args.back * T[:3, 2]
        look, up = eye + T[:3, 2], -T[:3, 1]
    else:
        eye, look, up = centre - np.array([0, 0, 2.0 + args.back]), centre, np.array([0, -1.0, 0])
    r.setup_camera(60.0, look, eye, up)
    o3d.io.write_image(args.out, r.render_to_image())
    return 0


if __name__ == "__main__":
    sys.exit(main())
