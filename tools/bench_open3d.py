#!/usr/bin/env python3
"""Open3D's tensor dense SLAM (`open3d.t.pipelines.slam.Model`) on a plain log folder, for comparison.

    vklabel bench fuse LOG --open3d PYTHON            # runs this script on the same frames, taking turns
    vklabel convert LOG FOLDER                        # or by hand: any log to a plain folder
    python3 tools/bench_open3d.py FOLDER [--voxel 0.01] [--device CPU:0] [--trajectory OUT.txt]

The peer the fusion issue names: frame-to-model point-to-plane ICP against a raycast of a
voxel-hashed TSDF, integration, and the raycast for the next frame (Open3D's
examples/python/t_reconstruction_system/dense_slam.py, with its defaults except the voxel size:
1 cm, as the issue's figure). `pip install open3d` (CPU wheels; Debian 12 also needs
libusb-1.0-0 and libgomp1). Frames are decoded before each frame's timer starts and not during
it, as `vklabel bench fuse` does on a CPU device; the time per frame covers tracking, integration
and raycasting. With --step it waits on stdin between runs of frames while the caller fuses the
same frames, so that both meet the machine at the same speed. Prints the
median and p99 ms per frame and writes the trajectory (TUM format: t tx ty tz qx qy qz qw,
quaternion x y z w; world = first camera) for the caller's ATE.
"""
import argparse
import os
import sys
import time


def read_camera(folder):
    """camera.yaml as `vklabel convert` writes it: flat `key: value` lines."""
    cam = {}
    with open(os.path.join(folder, "camera.yaml")) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if ":" in line:
                k, v = line.split(":", 1)
                cam[k.strip()] = v.strip()
    need = ["width", "height", "fx", "fy", "cx", "cy"]
    missing = [k for k in need if k not in cam]
    if missing:
        sys.exit("%s/camera.yaml: missing %s" % (folder, ", ".join(missing)))
    scale = cam.get("depth_units_per_metre", cam.get("depth_scale", "1000"))
    return {k: float(cam[k]) for k in need}, float(scale)


def quaternion_xyzw(R):
    import numpy as np

    w = np.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2.0
    x = np.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2.0
    y = np.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2.0
    z = np.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2.0
    x = np.copysign(x, R[2, 1] - R[1, 2])
    y = np.copysign(y, R[0, 2] - R[2, 0])
    z = np.copysign(z, R[1, 0] - R[0, 1])
    return x, y, z, w


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", help="plain log folder (camera.yaml, depth/, color/, timestamps.txt)")
    ap.add_argument("--voxel", type=float, default=0.01, help="TSDF voxel size in metres (default 0.01)")
    ap.add_argument("--device", default="CPU:0", help="Open3D device (default CPU:0)")
    ap.add_argument("--depth-max", type=float, default=3.0, help="depth cutoff in metres (default 3)")
    ap.add_argument("--block-count", type=int, default=40000, help="hash-map capacity in 16^3 blocks")
    ap.add_argument("--trajectory", help="write the estimated trajectory here (TUM format)")
    ap.add_argument("--step", type=int, default=0,
                    help="take turns with the caller: before the first frame and after every STEP frames, print "
                         "'step: waiting' and wait for a line on stdin; each run of frames ends with 'step: frames "
                         "A-B: median X ms' (vklabel bench fuse --interleave)")
    args = ap.parse_args()

    import numpy as np
    import open3d as o3d
    import open3d.core as o3c

    # Open3D warns on every frame that the raycast has no colour (dense_slam.py's setting too).
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    cam, depth_scale = read_camera(args.folder)
    depth_dir, color_dir = os.path.join(args.folder, "depth"), os.path.join(args.folder, "color")
    depth_files = sorted(os.listdir(depth_dir))
    color_files = sorted(os.listdir(color_dir)) if os.path.isdir(color_dir) else []
    if not depth_files:
        sys.exit("%s: no depth images" % depth_dir)
    if color_files and len(color_files) != len(depth_files):
        sys.exit("%s: %d colour images for %d depth images" % (args.folder, len(color_files), len(depth_files)))
    stamps_path = os.path.join(args.folder, "timestamps.txt")
    stamps = []
    if os.path.exists(stamps_path):
        with open(stamps_path) as f:
            stamps = [line.strip() for line in f if line.strip() and not line.startswith("#")]
    if len(stamps) != len(depth_files):
        stamps = ["%.6f" % (i / 30.0) for i in range(len(depth_files))]

    device = o3c.Device(args.device)
    K = o3c.Tensor([[cam["fx"], 0, cam["cx"]], [0, cam["fy"], cam["cy"]], [0, 0, 1]], o3c.Dtype.Float64)
    w, h = int(cam["width"]), int(cam["height"])
    # dense_slam.py's defaults: 16^3 blocks, truncation 8 voxels, depth 0.1-3 m, ICP distance 7 cm.
    T_frame_to_model = o3c.Tensor(np.identity(4))
    model = o3d.t.pipelines.slam.Model(args.voxel, 16, args.block_count, T_frame_to_model, device)
    input_frame = o3d.t.pipelines.slam.Frame(h, w, K, device)
    raycast_frame = o3d.t.pipelines.slam.Frame(h, w, K, device)
    depth_min, trunc, odometry_distance = 0.1, 8.0, 0.07

    def end_step(begin, end):
        print("step: frames %d-%d: median %.3f ms" % (begin, end - 1, float(np.median(ms[begin:end]))), flush=True)

    def wait_step(i):
        print("step: waiting before frame %d" % i, flush=True)
        if not sys.stdin.readline():
            sys.exit("step: the caller closed stdin before frame %d" % i)

    poses, ms, lost = [], [], 0
    for i, name in enumerate(depth_files):
        if args.step > 0 and i % args.step == 0:
            if i > 0:
                end_step(i - args.step, i)
            wait_step(i)
        depth = o3d.t.io.read_image(os.path.join(depth_dir, name)).to(device)
        color = o3d.t.io.read_image(os.path.join(color_dir, color_files[i])).to(device) if color_files else None
        t0 = time.perf_counter()
        input_frame.set_data_from_image("depth", depth)
        if color is not None:
            input_frame.set_data_from_image("color", color)
        if i > 0:
            try:
                result = model.track_frame_to_model(input_frame, raycast_frame, depth_scale, args.depth_max,
                                                    odometry_distance)
                T_frame_to_model = T_frame_to_model @ result.transformation
            except RuntimeError:  # Open3D throws when ICP finds too few correspondences
                lost += 1
        model.update_frame_pose(i, T_frame_to_model)
        model.integrate(input_frame, depth_scale, args.depth_max, trunc)
        model.synthesize_model_frame(raycast_frame, depth_scale, depth_min, args.depth_max, trunc, False)
        ms.append(1000.0 * (time.perf_counter() - t0))
        poses.append(T_frame_to_model.cpu().numpy())
        if (i + 1) % 50 == 0:
            print("  frame %d/%d: %.1f ms" % (i + 1, len(depth_files), ms[-1]), file=sys.stderr, flush=True)

    if args.step > 0 and ms:
        end_step((len(ms) - 1) // args.step * args.step, len(ms))
    if args.trajectory:
        with open(args.trajectory, "w") as f:
            f.write("# open3d slam.Model: timestamp tx ty tz qx qy qz qw (world = first camera, metres)\n")
            for t, T in zip(stamps, poses):
                x, y, z, qw = quaternion_xyzw(T[:3, :3])
                f.write("%s %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n" % (t, T[0, 3], T[1, 3], T[2, 3], x, y, z, qw))
    ms_sorted = sorted(ms)
    p99 = ms_sorted[min(len(ms) - 1, int(0.99 * (len(ms) - 1) + 0.5))]
    print("open3d %s on %s, %d threads available, voxel %.3f m: %d frames at %dx%d, %d tracking failures" %
          (o3d.__version__, args.device, os.cpu_count(), args.voxel, len(ms), w, h, lost))
    print("open3d slam.Model per frame: median %.2f ms, p99 %.2f ms" % (float(np.median(ms)), p99))
    return 0


if __name__ == "__main__":
    sys.exit(main())
