#!/usr/bin/env python3
"""How well a scene mesh agrees with the depth frames it was made from, on real data without a true
surface (docs/meshing.md, "Real data"): every n-th frame of a 7-Scenes-style folder
(frame-NNNNNN.depth.png in millimetres, frame-NNNNNN.pose.txt as T_world_camera) is compared pixel
by pixel with the mesh's depth seen from that frame's pose (rays cast through each valid pixel):
the absolute difference (median, p95, share within 5 mm), the share of pixels where the mesh
stands more than 1 cm in front of the measured depth (surface the frames do not show, such as
lips along edges), more than 1 cm behind it, and where the ray meets no mesh; then, per 0.5 m of
measured depth, the signed median (whether the mesh sits in front of or behind the frames).

  tools/mesh_depth_agreement.py MESH.ply FOLDER [--frames 5:250:20] [--fx 585 --fy 585 --cx 320 --cy 240]
      [--max-depth 2.0]

Needs Open3D (the peer's virtual environment, tools/bench_open3d_tsdf.py).
"""
import argparse
import os
import sys

import numpy as np
import open3d as o3d

from rgbd_folder import add_camera_arguments, read_depth_m


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh")
    ap.add_argument("folder")
    ap.add_argument("--frames", default="0:250:10", help="A:B:STEP (default %(default)s)")
    add_camera_arguments(ap)
    ap.add_argument("--max-depth", type=float, default=2.0, help="metres (default %(default)s)")
    a = ap.parse_args()

    mesh = o3d.io.read_triangle_mesh(a.mesh)
    if len(mesh.triangles) == 0:
        sys.exit(f"{a.mesh}: no triangles")
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))

    start, stop, step = (int(x) for x in a.frames.split(":"))
    diffs, depths = [], []
    for i in range(start, stop, step):
        stem = os.path.join(a.folder, f"frame-{i:06d}")
        depth_path, pose_path = stem + ".depth.png", stem + ".pose.txt"
        if not os.path.exists(depth_path) or not os.path.exists(pose_path):
            sys.exit(f"{depth_path} or {pose_path}: missing (frames {a.frames})")
        d = read_depth_m(depth_path)
        v, u = np.nonzero((d > 0) & (d <= a.max_depth))
        z = d[v, u]
        T = np.loadtxt(pose_path)
        rays_c = np.stack([(u - a.cx) / a.fx, (v - a.cy) / a.fy, np.ones_like(z)], axis=1)
        rays_w = rays_c @ T[:3, :3].T
        origins = np.broadcast_to(T[:3, 3], rays_w.shape)
        hit = scene.cast_rays(o3d.core.Tensor(np.hstack([origins, rays_w]).astype(np.float32)))["t_hit"].numpy()
        diffs.append(hit.astype(np.float64) - z)  # rays have unit z: t is the mesh's depth
        depths.append(z)
    diff = np.concatenate(diffs)
    depth = np.concatenate(depths)
    finite = np.isfinite(diff)
    mm = 1000.0
    ad = np.abs(diff[finite])
    print(f"{a.mesh}: {len(diffs)} frames, {len(diff)} pixels, {len(mesh.vertices)} vertices")
    print(f"  |mesh depth - measured|: median {np.median(ad) * mm:.2f} mm, p95 {np.percentile(ad, 95) * mm:.2f} mm, "
          f"within 5 mm {100 * (np.abs(diff) <= 0.005).mean():.1f} % of the pixels; signed median "
          f"{np.median(diff[finite]) * mm:+.2f} mm (+: the mesh behind)")
    print(f"  mesh > 1 cm in front: {100 * (diff < -0.01).mean():.2f} %; > 1 cm behind: {100 * (diff > 0.01).mean():.2f} %; "
          f"no mesh on the ray: {100 * (~finite).mean():.2f} %")
    # Single frames are noisy but unbiased about the surface: the signed median by depth shows
    # whether the mesh sits in front of or behind it where the noise grows.
    edges = np.arange(0.0, a.max_depth + 0.5, 0.5)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = finite & (depth > lo) & (depth <= min(hi, a.max_depth))
        if sel.sum() > 1000:
            print(f"  measured {lo:.1f}-{min(hi, a.max_depth):.1f} m: {sel.sum()} pixels, signed median "
                  f"{np.median(diff[sel]) * mm:+.2f} mm, |diff| median {np.median(np.abs(diff[sel])) * mm:.2f} mm")


if __name__ == "__main__":
    main()
