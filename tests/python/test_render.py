"""The renderer from Python: the same labels and masks as `vklabel render` writes, bit for bit,
and the labels + depth mode into numpy arrays and into the library's own buffers."""
import os

import numpy as np
import pytest

import vklabel
from vklabel import _core


def cli_labels(scene, frame):
    return np.asarray(_core.read_png_gray8(os.path.join(scene, "labels", "labelfusion", "images",
                                                        f"{frame + 1:010d}_labels.png")))


def test_full_render_equals_the_cli_export(device, synth_scene):
    scene = vklabel.Scene(synth_scene)
    assert scene.frames == list(range(len(scene)))
    renderer = vklabel.Renderer.from_scene(scene, device=device)
    sensor = np.stack([scene.read_frame(i)["depth"] for i in scene.frames])
    out = renderer.render(scene.T_world_camera, sensor_depth=sensor, masks=True)
    bop = os.path.join(synth_scene, "labels", "bop", "train", "000000")
    import json
    with open(os.path.join(bop, "scene_gt_info.json")) as f:
        gt_info = json.load(f)
    for n, frame in enumerate(scene.frames):
        np.testing.assert_array_equal(out["class_ids"][n], cli_labels(synth_scene, frame))
        for k in range(len(scene.objects)):
            for key, folder in (("masks", "mask"), ("masks_visib", "mask_visib")):
                png = np.asarray(_core.read_png_gray8(os.path.join(bop, folder, f"{frame:06d}_{k:06d}.png")))
                np.testing.assert_array_equal(out[key][n, k] * 255, png, err_msg=f"frame {frame} object {k} {key}")
            stats, info = out["objects"][n][k], gt_info[str(frame)][k]
            for key in ("px_count_all", "px_count_valid", "px_count_visib", "bbox_obj", "bbox_visib"):
                assert list(np.atleast_1d(stats[key])) == list(np.atleast_1d(info[key])), (frame, k, key)
    assert out["class_ids"].any(), "the scene's objects are in view"


def test_labels_mode_into_numpy_and_into_library_buffers(device, synth_scene):
    scene = vklabel.Scene(synth_scene)
    full = vklabel.Renderer.from_scene(scene, device=device).render(scene.T_world_camera)
    fast = vklabel.Renderer(scene.intrinsics, device=device, mode="labels", batch=2)
    meshes = {}
    objects = []
    for o in scene.objects:
        if o["mesh_path"] not in meshes:
            meshes[o["mesh_path"]] = fast.add_mesh(o["mesh_path"])
        objects.append({"mesh": meshes[o["mesh_path"]], "T_world_object": o["T_world_object"],
                        "class_id": o["class_id"], "instance_id": o["instance_id"]})
    fast.set_objects(objects)
    out = fast.render(scene.T_world_camera)
    n, h, w = len(scene.frames), scene.intrinsics["height"], scene.intrinsics["width"]
    assert out["class_ids"].shape == (n, h, w) and out["class_ids"].dtype == np.uint16
    assert out["depth"].dtype == np.float32
    # The compute rasteriser (lavapipe's default here) may give a pixel centre on an edge to the
    # other triangle: nearly every pixel agrees with the full mode's graphics pipeline.
    assert (out["instance_ids"] == full["instance_ids"]).mean() > 0.995
    assert np.array_equal(out["depth"] > 0, out["instance_ids"] > 0)
    # Rendering again into the same arrays, and into buffers made without numpy.
    again = fast.render(scene.T_world_camera, out=out)
    assert again["class_ids"] is out["class_ids"]
    raw = {key: vklabel.empty(code, [n, h, w]) for key, code in (("class_ids", "H"), ("instance_ids", "H"),
                                                                  ("depth", "f"))}
    fast.render(scene.T_world_camera, out=raw)
    for key in raw:
        np.testing.assert_array_equal(np.asarray(raw[key]), out[key])
    one = fast.render(scene.T_world_camera[1])
    np.testing.assert_array_equal(one["instance_ids"], out["instance_ids"][1])


def test_bad_input_names_the_argument(device, synth_scene):
    scene = vklabel.Scene(synth_scene)
    r = vklabel.Renderer(scene.intrinsics, device=device)
    with pytest.raises(ValueError, match=r"T_world_camera: expected 4x4 matrices"):
        r.render(np.zeros((2, 3, 4)))
    bent = np.eye(4)
    bent[0, 0] = 2.0
    with pytest.raises(ValueError, match=r"T_world_camera\[0\]"):
        r.render(bent)
    with pytest.raises(ValueError, match=r"depth: expected items of type 'f'"):
        r.render(np.eye(4), out={"depth": np.zeros((120, 160), np.float64)})
    with pytest.raises(ValueError, match=r"mode='full'"):
        r.render(np.eye(4), masks=True)
    with pytest.raises(ValueError, match=r"objects\[0\]: mesh 5 was not added"):
        r.set_objects([(5, np.eye(4), 1, 1)])
    with pytest.warns(UserWarning, match="looks like millimetres"):
        r.add_mesh(scene.objects[0]["mesh_path"], scale=100.0)
    with pytest.raises(vklabel.Error, match="no-such-mesh.obj: no such file"):
        r.add_mesh(os.path.join(synth_scene, "no-such-mesh.obj"))
    with pytest.raises(vklabel.Error, match="no-such-scene: not a scene folder"):
        vklabel.Scene(os.path.join(synth_scene, "no-such-scene"))
