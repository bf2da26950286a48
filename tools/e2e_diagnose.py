#!/usr/bin/env python3
"""Diagnostics of the end-to-end labelling check (tools/e2e_synth.sh) on its output folder
(build/test-output/align-e2e: synth/ is the generator's scene, fused/ the fused, aligned one).
docs/alignment.md, "End to end at 640x480", has what they found.

  offset  ROOT [--stride N]
      Per placed object: the frames' depth back-projected through the fused trajectory against the
      fused map's surfels near the object (mean signed distance along the surfel normal, + towards
      the camera), and both against the placed model's surface (along its outward normal).
  poses   ROOT
      Per placed object, its error in each frame's camera (the fused trajectory and placed pose
      against synth's): the mean translation in the object frame, and the mean rotation angle and
      its mean axis-angle vector in the object frame.
  ceiling ROOT OBJECT [--iterations N]
      The label IoU of OBJECT at its placed pose through the fused trajectory, and the best any
      object pose gives (Nelder-Mead over 6 DoF from the placed pose on the IoU summed over the
      frames against gt/): whether the trajectory or the object's fit limits its labels.
  silhouette ROOT OBJECT [--cost colour|depth|mask] [--height M] [--stride N] [--iterations N]
      Whether the frames could correct the placed pose without ground truth: the pose (Nelder-Mead)
      that best fits a box round the object (`colour`: object and background colour histograms per
      pixel; `depth`: object or table depth per pixel; `mask`: the outline against the pixels above
      the table), and the label IoU against gt/ there.
  ycbv [--iterations N] [--trials N]
      The colour fit on the shared real YCB-Video frame: each object's ground-truth pose perturbed
      (1 degree, 2 mm standard deviations per axis), fitted back, label IoU against its label mask.

Needs numpy and open3d (tools/setup.sh's venv has both).
"""
import argparse
import json
import re

import numpy as np
import open3d as o3d

FX = FY = 525.0  # the e2e test's camera (tests/align/e2e_synth_test.cpp), pixel centres at integers
CX, CY = 319.5, 239.5
W, H = 640, 480


def quat_matrix(x, y, z, w):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def read_trajectory(path):  # TUM lines: t tx ty tz qx qy qz qw -> T_world_camera
    poses = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        v = [float(x) for x in line.split()]
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = quat_matrix(*v[4:8]), v[1:4]
        poses.append(T)
    return poses


def read_objects(path):  # objects.yaml: name -> (instance_id, T_world_object)
    text = open(path).read()
    out = {}
    for block in text.split("- object: ")[1:]:
        name = block.split()[0]
        T = re.search(r"T_world_object: \[([^\]]*)\]", block).group(1)
        out[name] = (int(re.search(r"instance_id: (\d+)", block).group(1)),
                     np.array([float(x) for x in T.split(",")]).reshape(4, 4))
    return out


def model_mesh(name):
    return o3d.io.read_triangle_mesh("../shared/data/ycb-models/%s/textured.obj" % name)


class Nearest:
    """Nearest point within a bound, vectorised (Open3D's search)."""

    def __init__(self, points):
        self.nns = o3d.core.nns.NearestNeighborSearch(o3d.core.Tensor(np.ascontiguousarray(points, np.float64)))
        self.nns.knn_index()

    def query(self, q, bound):
        idx, d2 = self.nns.knn_search(o3d.core.Tensor(np.ascontiguousarray(q, np.float64)), 1)
        d = np.sqrt(d2.numpy()[:, 0])
        return np.where(d <= bound, d, np.inf), idx.numpy()[:, 0]


def offset(root, stride):
    fused, log = root + "/fused", root + "/synth/log"
    surfels = o3d.io.read_point_cloud(fused + "/map.ply")
    P, N = np.asarray(surfels.points), np.asarray(surfels.normals)
    near_map = Nearest(P)
    cams = read_trajectory(fused + "/trajectory.txt")
    depth_files = [l.split()[1] for l in open(log + "/depth.txt") if not l.startswith("#")]
    models = {}
    for name, (_, T) in read_objects(fused + "/objects.yaml").items():
        pc = model_mesh(name).sample_points_uniformly(40000, use_triangle_normal=True)
        pts = np.asarray(pc.points) @ T[:3, :3].T + T[:3, 3]
        models[name] = (Nearest(pts), pts, np.asarray(pc.normals) @ T[:3, :3].T, [])
    v, u = np.mgrid[0:H, 0:W]
    for i in range(0, len(depth_files), stride):
        d = np.asarray(o3d.io.read_image(log + "/" + depth_files[i])).astype(np.float64) / 5000.0
        ok = d > 0
        X = np.stack([(u[ok] - CX) / FX * d[ok], (v[ok] - CY) / FY * d[ok], d[ok]], 1)
        Q_all = X @ cams[i][:3, :3].T + cams[i][:3, 3]
        for near_model, pts, nrm, rows in models.values():
            dist, j = near_model.query(Q_all, 0.004)
            sel = np.isfinite(dist)
            if sel.sum() < 50:
                continue
            Q = Q_all[sel]
            dm, k = near_map.query(Q, 0.003)
            s = np.isfinite(dm)
            to_map = np.einsum("ij,ij->i", Q[s] - P[k[s]], N[k[s]])
            to_model = np.einsum("ij,ij->i", Q - pts[j[sel]], nrm[j[sel]])
            rows.append((to_map.mean(), to_model.mean()))
    print("signed distances, mm: frames vs map (mean of the per-frame means, their range), frames vs placed model, "
          "map surfels vs placed model")
    for name, (near_model, pts, nrm, rows) in models.items():
        a = 1e3 * np.array(rows)
        dist, j = near_model.query(P, 0.004)
        sel = np.isfinite(dist)
        map_to_model = 1e3 * np.einsum("ij,ij->i", P[sel] - pts[j[sel]], nrm[j[sel]])
        print("%-20s %2d frames  frames-map %+.3f (%+.2f..%+.2f)  frames-model %+.3f  map-model %+.3f" %
              (name, len(a), a[:, 0].mean(), a[:, 0].min(), a[:, 0].max(), a[:, 1].mean(), map_to_model.mean()))


def poses(root):
    cams_est, cams_gt = read_trajectory(root + "/fused/trajectory.txt"), read_trajectory(root + "/synth/trajectory.txt")
    gt = read_objects(root + "/synth/objects.yaml")
    for name, (_, T_est) in read_objects(root + "/fused/objects.yaml").items():
        d = [np.linalg.inv(np.linalg.inv(g) @ gt[name][1]) @ (np.linalg.inv(e) @ T_est) for e, g in zip(cams_est, cams_gt)]
        t = 1e3 * np.array([x[:3, 3] for x in d])
        angle = [np.degrees(np.arccos(np.clip((np.trace(x[:3, :3]) - 1) / 2, -1, 1))) for x in d]
        w = np.degrees(np.mean([[x[2, 1] - x[1, 2], x[0, 2] - x[2, 0], x[1, 0] - x[0, 1]] for x in d], 0) / 2)
        print("%-20s translation [%+.2f %+.2f %+.2f] mm (std %.2f %.2f %.2f), rotation %.3f deg, axis-angle "
              "[%+.3f %+.3f %+.3f] deg (object frame)" % (name, *t.mean(0), *t.std(0), np.mean(angle), *w))


def nelder_mead(cost, iterations):
    """Minimises cost(x) over x = (rotation vector, rad; translation, m) from 0."""
    simplex = [np.zeros(6)] + [np.eye(6)[k] * (np.radians(0.5) if k < 3 else 0.0005) for k in range(6)]
    f = [cost(x) for x in simplex]
    for _ in range(iterations):
        order = np.argsort(f)
        simplex, f = [simplex[k] for k in order], [f[k] for k in order]
        c = np.mean(simplex[:-1], 0)
        xr = 2 * c - simplex[-1]
        fr = cost(xr)
        if fr < f[0]:
            xe = 3 * c - 2 * simplex[-1]
            fe = cost(xe)
            simplex[-1], f[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < f[-2]:
            simplex[-1], f[-1] = xr, fr
        else:
            xc = (c + simplex[-1]) / 2
            fc = cost(xc)
            if fc < f[-1]:
                simplex[-1], f[-1] = xc, fc
            else:
                simplex = [simplex[0]] + [(s + simplex[0]) / 2 for s in simplex[1:]]
                f = [f[0]] + [cost(s) for s in simplex[1:]]
    b = int(np.argmin(f))
    return simplex[b], f[b]


def moved(T0, x):  # T0 moved by x = (rotation vector, rad; translation, m) in the object frame
    D = np.eye(4)
    D[:3, :3] = o3d.geometry.get_rotation_matrix_from_axis_angle(x[:3])
    D[:3, 3] = x[3:]
    return T0 @ D


def describe(x):
    return "%.3f deg [%s] and %.2f mm [%s]" % (
        np.degrees(np.linalg.norm(x[:3])), " ".join("%+.3f" % a for a in np.degrees(x[:3])),
        1e3 * np.linalg.norm(x[3:]), " ".join("%+.2f" % a for a in 1e3 * x[3:]))


def mask_iou(scene, frames, T_world_object):
    """IoU of the object's ray-cast mask against each frame's target mask, summed over the frames."""
    inter = union = 0
    for T_wc, rays, target in frames:
        hit = np.isfinite(cast_hits(scene, np.linalg.inv(T_world_object) @ T_wc, rays))
        inter, union = inter + np.sum(hit & target), union + np.sum(hit | target)
    return inter / union


def raycast_scene(name):
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(model_mesh(name)))
    return scene


def gt_frames(root, name):  # per frame: T_world_camera (fused), rays of a box round the object, its gt mask there
    instance = read_objects(root + "/synth/objects.yaml")[name][0]
    frames = []
    for i, T_wc in enumerate(read_trajectory(root + "/fused/trajectory.txt")):
        ids = np.asarray(o3d.io.read_image(root + "/synth/gt/%06d-instance.png" % i))
        vs, us = np.nonzero(ids == instance)
        if len(us) == 0:
            continue
        v, u = np.mgrid[max(vs.min() - 15, 0):min(vs.max() + 16, H), max(us.min() - 15, 0):min(us.max() + 16, W)]
        box = ids[v, u]
        keep = (box == instance) | (box == 0)  # other objects' pixels count for neither mask
        rays = np.stack([(u - CX) / FX, (v - CY) / FY, np.ones(u.shape)], -1)[keep]
        frames.append((T_wc, rays.astype(np.float32), (box == instance)[keep]))
    return frames


def ceiling(root, name, iterations):
    _, T0 = read_objects(root + "/fused/objects.yaml")[name]
    scene, frames = raycast_scene(name), gt_frames(root, name)
    print("%s at the placed pose: IoU %.4f over %d frames" % (name, mask_iou(scene, frames, T0), len(frames)))
    x, f = nelder_mead(lambda x: -mask_iou(scene, frames, moved(T0, x)), iterations)
    print("best IoU %.4f, %s from the placed pose (object frame), %d iterations" % (-f, describe(x), iterations))


BINS = 16  # colour histogram bins per channel


def colour_bins(rgb):
    q = rgb[..., :3].astype(int) * BINS // 256
    return (q[..., 0] * BINS + q[..., 1]) * BINS + q[..., 2]


def colour_log_posteriors(bins, inside):
    """Per colour bin, log P(object | colour) and log P(background | colour), from the colours
    inside and outside the object's mask at the starting pose (one histogram each, +1 per bin)."""
    h_object = 1.0 + np.bincount(bins[inside], minlength=BINS ** 3)
    h_background = 1.0 + np.bincount(bins[~inside], minlength=BINS ** 3)
    p_object, p_background = h_object / h_object.sum(), h_background / h_background.sum()
    return np.log(p_object / (p_object + p_background)), np.log(p_background / (p_object + p_background))


def cast_hits(scene, T_object_camera, rays):
    r = np.concatenate([np.broadcast_to(T_object_camera[:3, 3], rays.shape), rays @ T_object_camera[:3, :3].T], 1)
    return scene.cast_rays(o3d.core.Tensor(r.astype(np.float32)))["t_hit"].numpy()


def silhouette(root, name, iterations, cost_kind, height, stride):
    """The pose that best explains the frames in a box round the placed object, through the fused
    cameras, with no ground truth. `colour`: each pixel's colour is scored by the object's and the
    background's colour histograms (taken inside and outside the mask at the placed pose) as
    object where the object is ray-cast, background elsewhere (region-based, as PWP3D). `mask`:
    the IoU of the ray-cast mask against the pixels whose depth lies more than `height` above the
    table (scene.yaml's T_world_table). `depth`: the squared difference (truncated at 1 cm) between
    the measured depth and the depth of the object where it is ray-cast, of the table elsewhere.
    Pixels of the other placed objects count for none. The labels' IoU against gt/ is printed at
    both poses."""
    placed = read_objects(root + "/fused/objects.yaml")
    T0 = placed[name][1]
    T_world_table = np.array([float(v) for v in re.search(
        r"T_world_table: \[([^\]]*)\]", open(root + "/fused/scene.yaml").read()).group(1).split(",")]).reshape(4, 4)
    scene, others = raycast_scene(name), o3d.t.geometry.RaycastingScene()
    for other, (_, T) in placed.items():
        if other != name:
            others.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(model_mesh(other).transform(T)))
    vertices = np.asarray(model_mesh(name).vertices)
    listed = lambda f: [l.split()[1] for l in open(root + "/synth/log/" + f) if l.strip() and not l.startswith("#")]
    depth_files, colour_files = listed("depth.txt"), listed("rgb.txt")
    frames = []  # per frame: T_world_camera, rays, measured depth, the table's depth, foreground, colour bins
    for i, T_wc in enumerate(read_trajectory(root + "/fused/trajectory.txt")):
        if i % stride:
            continue
        p = (np.linalg.inv(T_wc) @ T0 @ np.c_[vertices, np.ones(len(vertices))].T)[:3]
        u, v = FX * p[0] / p[2] + CX, FY * p[1] / p[2] + CY
        u0, u1 = int(max(u.min() - 15, 0)), int(min(u.max() + 16, W))
        v0, v1 = int(max(v.min() - 15, 0)), int(min(v.max() + 16, H))
        if u0 >= u1 or v0 >= v1:
            continue
        v, u = np.mgrid[v0:v1, u0:u1]
        z = np.asarray(o3d.io.read_image(root + "/synth/log/" + depth_files[i]))[v, u] / 5000.0
        rays = np.stack([(u - CX) / FX, (v - CY) / FY, np.ones(u.shape)], -1).astype(np.float32)
        r_world = np.concatenate([np.broadcast_to(T_wc[:3, 3], rays.shape), rays @ T_wc[:3, :3].T], -1)
        other_hit = np.isfinite(others.cast_rays(o3d.core.Tensor(
            r_world.reshape(-1, 6).astype(np.float32)))["t_hit"].numpy()).reshape(z.shape)
        T_camera_table = np.linalg.inv(T_wc) @ T_world_table
        n = T_camera_table[:3, 2]
        table_depth = (n @ T_camera_table[:3, 3]) / (rays @ n)
        above = (T_camera_table[:3, 2] @ ((rays * z[..., None]).reshape(-1, 3) - T_camera_table[:3, 3]).T).reshape(z.shape)
        keep = (z > 0) & ~other_hit
        bins = colour_bins(np.asarray(o3d.io.read_image(root + "/synth/log/" + colour_files[i]))[v, u])
        frames.append((T_wc, rays[keep], z[keep], table_depth[keep], (above > height)[keep], bins[keep]))
    all_bins = np.concatenate([f[5] for f in frames])
    inside = np.concatenate([np.isfinite(cast_hits(scene, np.linalg.inv(T0) @ f[0], f[1])) for f in frames])
    log_object, log_background = colour_log_posteriors(all_bins, inside)

    def cost(T_world_object):
        total = 0.0
        for T_wc, rays, z, table_depth, foreground, bins in frames:
            t = cast_hits(scene, np.linalg.inv(T_world_object) @ T_wc, rays)  # = camera depth: rays have z 1
            if cost_kind == "colour":
                total -= np.sum(np.where(np.isfinite(t), log_object[bins], log_background[bins]))
            elif cost_kind == "depth":
                total += np.sum(np.minimum(np.abs(z - np.where(np.isfinite(t), t, table_depth)), 0.01) ** 2)
            else:
                hit = np.isfinite(t)
                total -= np.sum(hit & foreground) / max(np.sum(hit | foreground), 1) / len(frames)
        return total

    gt = gt_frames(root, name)
    print("%s at the placed pose: %s cost %.6f over %d frames, label IoU %.4f" %
          (name, cost_kind, cost(T0), len(frames), mask_iou(scene, gt, T0)))
    x, f = nelder_mead(lambda x: cost(moved(T0, x)), iterations)
    print("best %s cost %.6f, %s from the placed pose (object frame), %d iterations: label IoU %.4f" %
          (cost_kind, f, describe(x), iterations, mask_iou(scene, gt, moved(T0, x))))


def ycbv(iterations, trials):
    """The colour fit on ../shared/data/ycbv-frames (one real frame): the google_16k mesh is put in
    YCB-Video's model frame by ICP to points/<object>.xyz, its ground-truth pose perturbed and
    fitted back by the colour cost of `silhouette` (histograms from the perturbed pose)."""
    root = "../shared/data/ycbv-frames/"
    meta = json.load(open(root + "000001-meta.json"))
    K = np.array(meta["K"])
    bins_image = colour_bins(np.asarray(o3d.io.read_image(root + "000001-color.png")))
    label = np.asarray(o3d.io.read_image(root + "000001-label.png"))
    v, u = np.mgrid[0:label.shape[0], 0:label.shape[1]]
    rays_image = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones(u.shape)], -1).astype(np.float32)
    placed = {}  # name: (mesh, T_camera_mesh, class id)
    for o in meta["objects"]:
        mesh = model_mesh(o["name"])
        points = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.loadtxt(root + "points/%s.xyz" % o["name"])[:, :3]))
        samples = mesh.sample_points_uniformly(20000)
        init = np.eye(4)
        init[:3, 3] = points.get_center() - samples.get_center()
        T_ycbv_mesh = o3d.pipelines.registration.registration_icp(samples, points, 0.01, init).transformation
        placed[o["name"]] = (mesh, np.array(o["T_camera_object"]).reshape(4, 4) @ T_ycbv_mesh, o["class_id"])
    rng = np.random.default_rng(1)
    for name, (mesh, T_gt, class_id) in placed.items():
        scene, others = raycast_scene(name), o3d.t.geometry.RaycastingScene()
        for other, (m, T, _) in placed.items():
            if other != name:
                others.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(o3d.geometry.TriangleMesh(m).transform(T)))
        vs, us = np.nonzero(np.isfinite(cast_hits(scene, np.linalg.inv(T_gt), rays_image.reshape(-1, 3))).reshape(label.shape))
        box = (slice(max(vs.min() - 25, 0), vs.max() + 26), slice(max(us.min() - 25, 0), us.max() + 26))
        keep = ~np.isfinite(cast_hits(others, np.eye(4), rays_image[box].reshape(-1, 3))).reshape(label[box].shape)
        rays, bins, truth = rays_image[box][keep], bins_image[box][keep], (label[box] == class_id)[keep]

        def iou(T_camera_mesh):
            hit = np.isfinite(cast_hits(scene, np.linalg.inv(T_camera_mesh), rays))
            return np.sum(hit & truth) / np.sum(hit | truth)

        print("%s: label IoU %.4f at the ground-truth pose" % (name, iou(T_gt)))
        for _ in range(trials):
            x = np.r_[rng.normal(0, np.radians(1.0), 3), rng.normal(0, 0.002, 3)]
            T0 = moved(T_gt, x)
            log_object, log_background = colour_log_posteriors(bins, np.isfinite(cast_hits(scene, np.linalg.inv(T0), rays)))
            cost = lambda y: -np.sum(np.where(np.isfinite(cast_hits(scene, np.linalg.inv(moved(T0, y)), rays)),
                                              log_object[bins], log_background[bins]))
            y, _ = nelder_mead(cost, iterations)
            print("  perturbed by %.2f degrees, %.2f mm: label IoU %.4f, fitted %.4f" %
                  (np.degrees(np.linalg.norm(x[:3])), 1e3 * np.linalg.norm(x[3:]), iou(T0), iou(moved(T0, y))))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("offset")
    p.add_argument("root")
    p.add_argument("--stride", type=int, default=4, help="every N-th frame (default 4)")
    sub.add_parser("poses").add_argument("root")
    p = sub.add_parser("ceiling")
    p.add_argument("root")
    p.add_argument("object")
    p.add_argument("--iterations", type=int, default=300, help="Nelder-Mead iterations (default 300)")
    p = sub.add_parser("silhouette")
    p.add_argument("root")
    p.add_argument("object")
    p.add_argument("--iterations", type=int, default=200, help="Nelder-Mead iterations (default 200)")
    p.add_argument("--cost", choices=["colour", "depth", "mask"], default="colour", help="what is fitted (default colour)")
    p.add_argument("--height", type=float, default=0.004, help="mask: foreground above the table, m (default 0.004)")
    p.add_argument("--stride", type=int, default=2, help="every N-th frame (default 2)")
    p = sub.add_parser("ycbv")
    p.add_argument("--iterations", type=int, default=150, help="Nelder-Mead iterations (default 150)")
    p.add_argument("--trials", type=int, default=3, help="perturbations per object (default 3)")
    a = parser.parse_args()
    if a.command == "offset":
        offset(a.root, a.stride)
    elif a.command == "poses":
        poses(a.root)
    elif a.command == "ceiling":
        ceiling(a.root, a.object, a.iterations)
    elif a.command == "ycbv":
        ycbv(a.iterations, a.trials)
    else:
        silhouette(a.root, a.object, a.iterations, a.cost, a.height, a.stride)


if __name__ == "__main__":
    main()
