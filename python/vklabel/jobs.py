"""The jobs of the command line from Python: each runs as its command does (same options, files
and errors) without the GIL. progress(done, total) is called after each frame (fuse, mesh) or
batch of frames (render_labels); Ctrl-C, or an exception raised by progress, stops the job: fuse
and mesh then write what they have so far, render_labels keeps the frames written (a re-run
writes only the rest), and the exception is raised."""
import os
import warnings

from vklabel import _core


def _device(device):
    return device if device is not None else _core.Device()


def fuse(log, scene, library="", start=0, frames=-1, downsample=1, progress=None, device=None):
    """`vklabel fuse LOG -o SCENE`: surfel fusion into SCENE (trajectory.txt, map.ply,
    fusion_log.csv, scene.yaml). Returns frames, fused, log_frames, lost, loops, surfels, stopped."""
    from vklabel import _jobs  # fusion is a module of its own (vklabel._jobs)
    return _jobs.fuse(_device(device), os.fspath(log), os.fspath(scene), os.fspath(library), start, frames,
                      downsample, progress)


def mesh(scene, out="", frames="", progress=None, device=None, **config):
    """`vklabel mesh SCENE`: the TSDF scene mesh (SCENE/mesh.ply unless out). frames: "A:B" or "".
    config: voxel_m, truncation_m, max_blocks (defaults as `vklabel mesh --help`).
    Returns out, frames, unposed, vertices, triangles, stopped."""
    from vklabel import _jobs
    return _jobs.mesh(_device(device), os.fspath(scene), out=os.fspath(out), frames=frames, progress=progress,
                      **config)


def render_labels(scene, formats="labelfusion,bop,coco", frames="", out="", progress=None, warning=None,
                  device=None, **options):
    """`vklabel render SCENE`: labels for every frame, written as LabelFusion, BOP and COCO under
    SCENE/labels (or out); warning(text) for each warning, by default warnings.warn. options:
    batch, jobs, visibility_delta_m, pixel_centre ('integer' or 'half'), defaults as
    `vklabel render --help`. Returns out_dir, device, frames_in_range, rendered, skipped,
    seconds, gpu_ms."""
    if warning is None:
        def warning(text):
            warnings.warn(text, stacklevel=3)
    return _core.render_labels(_device(device), os.fspath(scene), formats=formats, frames=frames,
                               out=os.fspath(out), progress=progress, warning=warning, **options)
