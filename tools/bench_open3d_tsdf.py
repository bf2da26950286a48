#!/usr/bin/env python3
"""Open3D's TSDF integration and marching cubes on a plain log folder with known poses, for comparison.

    vklabel bench mesh SCENE --open3d PYTHON          # runs this script on the same frames and poses
    python3 tools/bench_open3d_tsdf.py FOLDER --voxel 0.004 --truncation 0.016 --out mesh.ply [--device CUDA:0]

The peer the meshing issue names: `open3d.t.geometry.VoxelBlockGrid` (voxel hashing, 8^3 blocks
as vklabel's) with `compute_unique_block_coordinates` + `integrate` per frame, then
`extract_triangle_mesh` (Open3D's examples/python/t_reconstruction_system/integrate.py). The
folder is what `vklabel bench mesh` writes: camera.yaml, depth/, color/, timestamps.txt and
groundtruth.txt holding T_world_camera of each frame (TUM: t tx ty tz qx qy qz qw, quaternion
x y z w). Truncation is passed as Open3D's trunc_voxel_multiplier (truncation / voxel). Images
are decoded and moved to the device before the timers start. Prints the integration time per
frame and the marching cubes time, and writes the mesh (PLY, metres, world frame).
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_open3d import read_camera  # noqa: E402  (camera.yaml as vklabel writes it)


def read_poses(path):
    import numpy as np

    poses = []
    with open(path) as f:
        for line in f:
            v = line.split()
            if not v or v[0].startswith("#"):
                continue
            tx, ty, tz, qx, qy, qz, qw = (float(x) for x in v[1:8])
            R = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                          [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                          [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
            T = np.identity(4)
            T[:3, :3], T[:3, 3] = R, (tx, ty, tz)
            poses.append(T)
    return poses


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", help="plain log folder with groundtruth.txt (the poses to integrate at)")
    ap.add_argument("--voxel", type=float, default=0.005, help="voxel size in metres (default 0.005)")
    ap.add_argument("--truncation", type=float, default=0.0, help="truncation in metres (default: four voxels)")
    ap.add_argument("--depth-max", type=float, default=3.0, help="depth cutoff in metres (default 3)")
    ap.add_argument("--block-count", type=int, default=100000, help="hash-map capacity in 8^3 blocks")
    ap.add_argument("--weight-threshold", type=float, default=3.0,
                    help="marching cubes skips voxels of less weight (Open3D's default 3)")
    ap.add_argument("--device", default="CPU:0", help="Open3D device (default CPU:0)")
    ap.add_argument("--out", required=True, help="mesh to write (.ply)")
    args = ap.parse_args()

    import numpy as np
    import open3d as o3d
    import open3d.core as o3c

    cam, depth_scale = read_camera(args.folder)
    depth_dir, color_dir = os.path.join(args.folder, "depth"), os.path.join(args.folder, "color")
    depth_files = sorted(os.listdir(depth_dir))
    color_files = sorted(os.listdir(color_dir)) if os.path.isdir(color_dir) else []
    poses = read_poses(os.path.join(args.folder, "groundtruth.txt"))
    if len(poses) != len(depth_files):
        sys.exit("%s: %d poses for %d depth images" % (args.folder, len(poses), len(depth_files)))
    device = o3c.Device(args.device)
    K = o3c.Tensor([[cam["fx"], 0, cam["cx"]], [0, cam["fy"], cam["cy"]], [0, 0, 1]], o3c.Dtype.Float64)
    trunc = (args.truncation if args.truncation > 0 else 4 * args.voxel) / args.voxel
    frames = []
    for i, name in enumerate(depth_files):
        depth = o3d.t.io.read_image(os.path.join(depth_dir, name)).to(device)
        color = o3d.t.io.read_image(os.path.join(color_dir, color_files[i])).to(device) if color_files else None
        extrinsic = o3c.Tensor(np.linalg.inv(poses[i]), o3c.Dtype.Float64)  # world -> camera
        frames.append((depth, color, extrinsic))

    names = ("tsdf", "weight", "color") if color_files else ("tsdf", "weight")
    vbg = o3d.t.geometry.VoxelBlockGrid(attr_names=names, attr_dtypes=(o3c.float32,) * len(names),
                                        attr_channels=((1), (1), (3))[:len(names)], voxel_size=args.voxel,
                                        block_resolution=8, block_count=args.block_count, device=device)
    t0 = time.perf_counter()
    for depth, color, extrinsic in frames:
        blocks = vbg.compute_unique_block_coordinates(depth, K, extrinsic, depth_scale, args.depth_max, trunc)
        if color is not None:
            vbg.integrate(blocks, depth, color, K, extrinsic, depth_scale, args.depth_max, trunc)
        else:
            vbg.integrate(blocks, depth, K, extrinsic, depth_scale, args.depth_max, trunc)
    o3c.cuda.synchronize() if device.get_type() == o3c.Device.DeviceType.CUDA else None
    integrate_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    mesh = vbg.extract_triangle_mesh(weight_threshold=args.weight_threshold)
    o3c.cuda.synchronize() if device.get_type() == o3c.Device.DeviceType.CUDA else None
    mc_s = time.perf_counter() - t0
    legacy = mesh.to_legacy()
    o3d.io.write_triangle_mesh(args.out, legacy)
    print("open3d %s VoxelBlockGrid on %s, %d threads available: %d frames at %dx%d, voxel %.1f mm, truncation %.1f mm, "
          "%d blocks, %d vertices, %d triangles" %
          (o3d.__version__, args.device, os.cpu_count(), len(frames), int(cam["width"]), int(cam["height"]),
           1e3 * args.voxel, 1e3 * trunc * args.voxel, vbg.hashmap().size(), len(legacy.vertices),
           len(legacy.triangles)))
    print("open3d marching cubes: %.2f ms" % (1e3 * mc_s))
    print("open3d integration: %.3f ms/frame" % (1e3 * integrate_s / len(frames)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
