"""Iterating `vklabel render`'s exports of a synthetic scene as PyTorch-style datasets."""
import json
import os

import numpy as np
import pytest

import vklabel


def test_bop_dataset_items(synth_scene):
    scene = vklabel.Scene(synth_scene)
    data = vklabel.BopDataset(os.path.join(synth_scene, "labels", "bop"))
    assert len(data) == len(scene.frames)
    with open(os.path.join(synth_scene, "labels", "bop", "train", "000000", "scene_gt.json")) as f:
        scene_gt = json.load(f)
    for i, item in enumerate(data):  # the __getitem__ protocol: stops at IndexError
        h, w = scene.intrinsics["height"], scene.intrinsics["width"]
        assert item["scene_id"] == 0 and item["image_id"] == scene.frames[i]
        assert item["rgb"].shape == (h, w, 3) and item["rgb"].dtype == np.uint8
        assert item["depth"].shape == (h, w) and item["depth"].dtype == np.float32
        np.testing.assert_allclose(item["depth"], scene.read_frame(scene.frames[i])["depth"], atol=0.0011)
        n = len(scene.objects)
        assert list(item["obj_ids"]) == [g["obj_id"] for g in scene_gt[str(item["image_id"])]]
        assert item["T_camera_object"].shape == (n, 4, 4)
        T_camera_world = np.linalg.inv(scene.T_world_camera[i])
        for k, o in enumerate(scene.objects):
            np.testing.assert_allclose(item["T_camera_object"][k], T_camera_world @ o["T_world_object"], atol=1e-6)
        assert item["masks"].shape == (n, h, w) and set(np.unique(item["masks"])) <= {0, 1}
        assert (item["masks_visib"] <= item["masks"]).all()
        np.testing.assert_array_equal(item["masks_visib"].reshape(n, -1).sum(1), item["px_count_visib"])
        np.testing.assert_allclose(item["K"][0, 0], scene.intrinsics["fx"])
    assert data[-1]["image_id"] == scene.frames[-1]
    with pytest.raises(IndexError):
        data[len(data)]


def test_labelfusion_dataset_items(synth_scene):
    scene = vklabel.Scene(synth_scene)
    data = vklabel.LabelFusionDataset(os.path.join(synth_scene, "labels", "labelfusion"))
    assert len(data) == len(scene.frames)
    item = data[1]
    assert item["index"] == scene.frames[1]
    assert item["labels"].shape == (scene.intrinsics["height"], scene.intrinsics["width"])
    labels_in_image = set(np.unique(item["labels"])) - {0}
    assert {o["label"] for o in item["objects"]} == labels_in_image
    for o in item["objects"]:
        assert o["num_pixels"] > 0 and o["T_camera_object"].shape == (4, 4)


def test_missing_split_is_named(synth_scene):
    with pytest.raises(FileNotFoundError, match="no 'val' split"):
        vklabel.BopDataset(os.path.join(synth_scene, "labels", "bop"), split="val")
