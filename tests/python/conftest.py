"""Fixtures of the Python package's tests (ctest runs them: tests/python/CMakeLists.txt): the device
($VKLABEL_TEST_DEVICE, e.g. llvmpipe), the CLI ($VKLABEL_BINARY), the shared data ($VKLABEL_DATA)
and one small synthetic scene with its CLI export, made once per run."""
import os
import shutil
import subprocess

import pytest

import vklabel

DATA = os.environ.get("VKLABEL_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "data"))
MODELS = os.path.join(DATA, "ycb-models")
FRAMES = 4


def run_cli(*args):
    binary = os.environ.get("VKLABEL_BINARY")
    if not binary:
        pytest.skip("VKLABEL_BINARY (the vklabel CLI) is not set: run these tests through ctest")
    result = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
    assert result.returncode == 0, f"vklabel {' '.join(map(str, args))} failed:\n{result.stderr}"
    return result


@pytest.fixture(scope="session")
def device():
    return vklabel.Device(os.environ.get("VKLABEL_TEST_DEVICE", ""))


@pytest.fixture(scope="session")
def output_dir():
    folder = os.environ.get("VKLABEL_TEST_OUTPUT", "/tmp/vklabel-python-tests")
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    return folder


@pytest.fixture(scope="session")
def synth_scene(output_dir):
    """A 4-frame, 3-object YCB scene at 160x120 with `vklabel render`'s LabelFusion and BOP export."""
    if not os.path.isdir(MODELS):
        pytest.skip(f"{MODELS}: the YCB models are not there (set VKLABEL_DATA)")
    scene = os.path.join(output_dir, "scene")
    run_cli("synth", scene, "--models", MODELS, "--frames", FRAMES, "--width", 160, "--height", 120,
            "--num-objects", 3, "--seed", 7)
    run_cli("render", scene, "--format", "labelfusion,bop")
    return scene
