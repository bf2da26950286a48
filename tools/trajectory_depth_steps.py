#!/usr/bin/env python3
"""Which of two trajectories the depth frames support, step by step (docs/benchmarks.md, "Where the
7-Scenes ATE comes from"): for each pair of consecutive frames of a 7-Scenes-style folder
(frame-NNNNNN.depth.png in millimetres, frame-NNNNNN.pose.txt as T_world_camera), the later frame's
depth is moved into the earlier one by each trajectory's relative pose and compared pixel by pixel
(median absolute difference, share within 1 cm). A reference step that the depth supports far less
than the estimate's is an error of the reference, not of the estimate. Prints the pairs where one
trajectory is worse by more than --margin and a summary.

  tools/trajectory_depth_steps.py FOLDER ESTIMATE.txt [--frames 0:500] [--margin 5]
      [--fx 585 --fy 585 --cx 320 --cy 240] [--max-depth 3.0]

ESTIMATE is a TUM file (timestamp tx ty tz qx qy qz qw), one line per frame from frame 0 in frame
order, as `vklabel fuse` writes trajectory.txt for a whole log. Needs numpy and Open3D (the peer's virtual environment).
"""
import argparse
import os
import sys

import numpy as np

from rgbd_folder import add_camera_arguments, read_depth_m


def tum_poses(path):
    poses = []
    for n, line in enumerate(open(path), 1):
        if not line.strip() or line.startswith("#"):
            continue
        v = [float(x) for x in line.split()]
        if len(v) != 8:
            sys.exit(f"{path}:{n}: expected 8 numbers (timestamp tx ty tz qx qy qz qw), got {len(v)}")
        x, y, z, w = np.array(v[4:8]) / np.linalg.norm(v[4:8])
        T = np.eye(4)
        T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
        T[:3, 3] = v[1:4]
        poses.append(T)
    return poses


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder")
    ap.add_argument("estimate")
    ap.add_argument("--frames", default="0:500", help="A:B, frames A..B-1 (default %(default)s)")
    ap.add_argument("--margin", type=float, default=5.0, help="mm of median disagreement (default %(default)s)")
    add_camera_arguments(ap)
    ap.add_argument("--max-depth", type=float, default=3.0, help="metres (default %(default)s)")
    a = ap.parse_args()

    start, stop = (int(x) for x in a.frames.split(":"))
    est = tum_poses(a.estimate)
    if len(est) < stop:
        sys.exit(f"{a.estimate}: {len(est)} poses, frames {a.frames} need {stop} (one per frame from frame 0)")

    def frame(i):
        stem = os.path.join(a.folder, f"frame-{i:06d}")
        if not os.path.exists(stem + ".depth.png") or not os.path.exists(stem + ".pose.txt"):
            sys.exit(f"{stem}.depth.png or .pose.txt: missing (frames {a.frames})")
        return read_depth_m(stem + ".depth.png"), np.loadtxt(stem + ".pose.txt")

    def disagreement(z_i, z_j, T_i_j):
        v, u = np.nonzero((z_j > 0) & (z_j <= a.max_depth))
        z = z_j[v, u]
        p = T_i_j[:3, :3] @ np.stack([(u - a.cx) / a.fx * z, (v - a.cy) / a.fy * z, z]) + T_i_j[:3, 3:]
        uu = np.round(p[0] / p[2] * a.fx + a.cx).astype(int)
        vv = np.round(p[1] / p[2] * a.fy + a.cy).astype(int)
        inside = (p[2] > 0) & (uu >= 0) & (uu < z_i.shape[1]) & (vv >= 0) & (vv < z_i.shape[0])
        measured = z_i[vv[inside], uu[inside]]
        seen = measured > 0
        r = np.abs(measured[seen] - p[2][inside][seen])
        return 1000.0 * np.median(r), np.mean(r < 0.01)

    z_prev, ref_prev = frame(start)
    ref_worse, est_worse, rows = [], [], []
    for i in range(start, stop - 1):
        z_next, ref_next = frame(i + 1)
        ref = disagreement(z_prev, z_next, np.linalg.inv(ref_prev) @ ref_next)
        mine = disagreement(z_prev, z_next, np.linalg.inv(est[i]) @ est[i + 1])
        rows.append((ref[0], mine[0]))
        step_ref = 1000.0 * np.linalg.norm((np.linalg.inv(ref_prev) @ ref_next)[:3, 3])
        step_est = 1000.0 * np.linalg.norm((np.linalg.inv(est[i]) @ est[i + 1])[:3, 3])
        if abs(ref[0] - mine[0]) > a.margin:
            (ref_worse if ref[0] > mine[0] else est_worse).append(i)
            print(f"{i} -> {i + 1}: reference step {step_ref:.1f} mm, depth {ref[0]:.2f} mm median, {ref[1]:.3f} "
                  f"within 1 cm | estimate step {step_est:.1f} mm, {mine[0]:.2f} mm, {mine[1]:.3f}")
        z_prev, ref_prev = z_next, ref_next
    r = np.array(rows)
    print(f"{len(rows)} steps: median depth disagreement reference {np.median(r[:, 0]):.2f} mm, "
          f"estimate {np.median(r[:, 1]):.2f} mm; the estimate's smaller in {int((r[:, 1] < r[:, 0]).sum())}; "
          f"worse by more than {a.margin:g} mm: reference at {ref_worse or 'none'}, estimate at {est_worse or 'none'}")


if __name__ == "__main__":
    main()
