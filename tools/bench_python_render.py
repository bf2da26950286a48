#!/usr/bin/env python3
"""Frames per second of rendering labels + depth into arrays from Python (docs/benchmarks.md).

The renderer is made once (mode='labels': class ids, instance ids, depth of the nearest object),
YCB meshes are placed on a grid and the camera orbits them; each render() call renders --chunk
frames into arrays reused from call to call, and the time of --frames frames is taken, the median
of --passes passes. Needs only the vklabel package (build/python or installed) and the meshes:
without numpy the outputs are vklabel.Array buffers (numpy, when present, changes nothing here).

  PYTHONPATH=build/python python3 tools/bench_python_render.py --models ../shared/data/ycb-models
"""
import argparse
import array
import math
import os
import statistics
import sys
import time

import vklabel
from vklabel import _arrays


def ycb_meshes(models, count):
    found = []
    for name in sorted(os.listdir(models)):
        for rel in ("textured.obj", os.path.join("google_16k", "textured.obj")):
            if os.path.isfile(os.path.join(models, name, rel)):
                found.append(os.path.join(models, name, rel))
                break
    if len(found) < count:
        sys.exit(f"{models}: {len(found)} YCB meshes (<name>/textured.obj), --objects asks for {count}")
    return found[:count]


def look_at(eye, target):
    """T_world_camera, row-major 16 floats: camera z towards target, x right, y down (world z up)."""
    z = [t - e for t, e in zip(target, eye)]
    n = math.sqrt(sum(v * v for v in z))
    z = [v / n for v in z]
    x = [z[1], -z[0], 0.0]  # z x (0, 0, 1)
    n = math.sqrt(sum(v * v for v in x))
    x = [v / n for v in x]
    y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]  # z x x
    return [x[0], y[0], z[0], eye[0], x[1], y[1], z[1], eye[1], x[2], y[2], z[2], eye[2], 0, 0, 0, 1]


def translation(x, y, z):
    return array.array("d", [1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1])


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--models", default="../shared/data/ycb-models", help="YCB models folder (default %(default)s)")
    p.add_argument("--objects", type=int, default=6, help="YCB objects placed (default %(default)s)")
    p.add_argument("--width", type=int, default=640, help="image width (default %(default)s)")
    p.add_argument("--height", type=int, default=480, help="image height (default %(default)s)")
    p.add_argument("--frames", type=int, default=2048, help="frames per pass (default %(default)s)")
    p.add_argument("--chunk", type=int, default=256, help="frames per render() call (default %(default)s)")
    p.add_argument("--batch", type=int, default=64, help="frames per GPU submission (default %(default)s)")
    p.add_argument("--passes", type=int, default=5, help="passes; the median is reported (default %(default)s)")
    p.add_argument("--device", default="", help="device index or name substring (default: vklabel's choice)")
    o = p.parse_args()
    if o.frames < 1 or o.chunk < 1 or o.passes < 1:
        sys.exit("--frames, --chunk and --passes must be at least 1")

    device = vklabel.Device(o.device)
    f = 525.0 * o.width / 640.0
    K = {"width": o.width, "height": o.height, "fx": f, "fy": f, "cx": (o.width - 1) / 2, "cy": (o.height - 1) / 2}
    renderer = vklabel.Renderer(K, device=device, mode="labels", batch=o.batch)
    objects = []
    for k, path in enumerate(ycb_meshes(o.models, o.objects)):
        mesh = renderer.add_mesh(path)
        objects.append((mesh, translation(0.2 * (k % 3 - 1), 0.2 * (k // 3 - 0.5), 0.0), k + 1, k + 1))
    renderer.set_objects(objects)

    chunk = min(o.chunk, o.frames)
    frames = chunk * -(-o.frames // chunk)  # whole calls, so one set of arrays serves them all
    poses = []  # one orbit over the pass's frames, 0.7 m out and 0.5 m up
    for i in range(frames):
        a = 2 * math.pi * i / frames
        poses.append(array.array("d", look_at([0.7 * math.cos(a), 0.7 * math.sin(a), 0.5], [0.0, 0.0, 0.0])))
    calls = [array.array("d", [v for pose in poses[s:s + chunk] for v in pose]) for s in range(0, frames, chunk)]
    out = renderer.render(calls[0])  # pipelines, buffers; its arrays are reused by every later call

    rates, gpu = [], []
    for _ in range(o.passes):
        gpu_ms = 0.0
        t0 = time.perf_counter()
        for c in calls:
            renderer.render(c, out=out)
            gpu_ms += renderer.last_gpu_ms
        rates.append(frames / (time.perf_counter() - t0))
        gpu.append(gpu_ms / frames)
    first = memoryview(out["instance_ids"]).cast("B").cast("H")[:o.width * o.height]
    covered = sum(1 for v in first if v)
    print(f"device: {device.name} ({device.driver})")
    print(f"arrays: {'numpy' if _arrays.numpy is not None else 'vklabel.Array (no numpy)'}; python {sys.version.split()[0]}")
    print(f"scene: {o.objects} YCB objects, {o.width}x{o.height}, {frames} frames per pass, {chunk} per render() "
          f"call, batch {o.batch}; object pixels in the first frame: {covered}")
    print(f"labels + depth into arrays: {statistics.median(rates):.1f} frames/s (median of {o.passes}; "
          f"passes {', '.join(f'{r:.1f}' for r in rates)}), GPU {statistics.median(gpu):.3f} ms/frame")


if __name__ == "__main__":
    main()
