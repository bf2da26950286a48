"""The label, fuse and mesh jobs from Python: progress callbacks, and stopping a job from one."""
import os
import shutil
import signal
import threading

import pytest

import vklabel

from conftest import FRAMES


def test_render_job_reports_progress_and_resumes_after_a_stop(device, synth_scene, output_dir):
    out = os.path.join(output_dir, "render-job")
    calls = []

    def stop_after_the_first_batch(done, total):
        calls.append((done, total))
        if done > 0:
            raise KeyboardInterrupt  # what Ctrl-C raises inside the callback

    with pytest.raises(KeyboardInterrupt):
        vklabel.render_labels(synth_scene, formats="labelfusion", out=out, batch=1, jobs=1,
                              progress=stop_after_the_first_batch, device=device)
    assert calls[0] == (0, FRAMES) and len(calls) == 2
    images = os.path.join(out, "labelfusion", "images")
    complete = sum(os.path.isfile(os.path.join(images, f"{n + 1:010d}_utime.txt")) for n in range(FRAMES))
    calls.clear()
    result = vklabel.render_labels(synth_scene, formats="labelfusion", out=out, batch=1, jobs=1,
                                   progress=lambda done, total: calls.append((done, total)), device=device)
    assert result["skipped"] == complete < FRAMES and result["rendered"] == FRAMES - complete
    assert calls[0] == (0, result["rendered"]) and calls[-1] == (result["rendered"], result["rendered"])
    for n in range(FRAMES):
        assert os.path.isfile(os.path.join(images, f"{n + 1:010d}_labels.png"))


def test_render_job_errors_name_the_input(device, synth_scene):
    with pytest.raises(vklabel.Error, match="--frames"):
        vklabel.render_labels(synth_scene, frames="2:99", device=device)


def test_fuse_and_mesh_jobs_call_progress(device, synth_scene, output_dir):
    fused = os.path.join(output_dir, "fused")
    shutil.rmtree(fused, ignore_errors=True)
    calls = []
    result = vklabel.fuse(os.path.join(synth_scene, "log"), fused, progress=lambda d, t: calls.append((d, t)),
                          device=device)
    assert result["frames"] == FRAMES and not result["stopped"]
    assert calls == [(n, FRAMES) for n in range(1, FRAMES + 1)]
    assert os.path.isfile(os.path.join(fused, "trajectory.txt"))

    calls.clear()
    result = vklabel.mesh(synth_scene, out=os.path.join(output_dir, "mesh.ply"), voxel_m=0.01,
                          progress=lambda d, t: calls.append((d, t)), device=device)
    assert calls[-1] == (FRAMES, FRAMES) and result["triangles"] > 0 and os.path.isfile(result["out"])


def trajectory_poses(scene):
    with open(os.path.join(scene, "trajectory.txt")) as f:
        return [line for line in f if line.strip() and not line.startswith("#")]


def test_ctrl_c_stops_a_running_job(device, synth_scene, output_dir):
    """A real SIGINT while the fuse job runs without a callback: the job's own check raises it."""
    fused = os.path.join(output_dir, "fused-ctrl-c")
    shutil.rmtree(fused, ignore_errors=True)
    timer = threading.Timer(0.01, os.kill, (os.getpid(), signal.SIGINT))  # runs while the job holds no GIL
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            vklabel.fuse(os.path.join(synth_scene, "log"), fused, device=device)
    finally:
        timer.join()
    assert 1 <= len(trajectory_poses(fused)) < FRAMES  # stopped after a frame, what it fused written


def test_a_stopped_fuse_writes_what_it_fused(device, synth_scene, output_dir):
    fused = os.path.join(output_dir, "fused-stopped")
    shutil.rmtree(fused, ignore_errors=True)

    def stop_at_two(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        vklabel.fuse(os.path.join(synth_scene, "log"), fused, progress=stop_at_two, device=device)
    assert len(trajectory_poses(fused)) == 2
