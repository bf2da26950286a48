#!/usr/bin/env python3
"""One dataset from three synthetic scenes, checked with bop_toolkit's loaders and pycocotools.

Usage: check_dataset.py VKLABEL DATA_DIR BOP_TOOLKIT WORK_DIR (BOP_TOOLKIT: a checkout of
github.com/thodan/bop_toolkit or a bare git directory of it). Generates three tiny scenes
with `vklabel synth`, builds a dataset of them with `vklabel dataset build` (train, val, test),
then checks:
  * the BOP structure of bop_toolkit's docs/bop_datasets_format.md, read with bop_toolkit_lib's
    own loaders (inout.load_json / load_scene_gt / load_scene_camera / load_cam_params,
    misc.get_symmetry_transformations) from BOP_TOOLKIT;
  * test_targets_bop19.json equals inout.get_im_targets over the test scenes;
  * pycocotools loads each COCO file, image and annotation ids are unique, every file_name
    exists, and COCOeval of the ground truth against itself gives AP 1.0 (bbox and segm);
  * a second build keeps every scene, and one that lost a file replaces that scene only.
Exit status 0 when all hold.
"""
import io
import json
import os
import shutil
import subprocess
import sys
import types
import contextlib

import numpy as np
from pycocotools.coco import COCO
from pycocotools.cocoeval import COCOeval

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(cmd):
    res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if res.returncode != 0:
        sys.exit("command failed: %s\n%s" % (" ".join(cmd), res.stdout))
    return res.stdout


def import_bop_toolkit(git_dir, work):
    if os.path.isdir(os.path.join(git_dir, "bop_toolkit_lib")):  # a checkout rather than a bare repository
        work = git_dir
    else:
        copy_bop_toolkit(git_dir, work)
    # inout and misc import image and geometry packages at the top (imageio, pypng, scipy) that
    # the test venv does not have; the loaders used here never call them.
    for name in ["imageio", "imageio.v2", "png", "scipy", "scipy.spatial"]:
        try:
            __import__(name)
        except ImportError:
            sys.modules[name] = types.ModuleType(name)
    if not hasattr(sys.modules["scipy.spatial"], "distance"):
        sys.modules["scipy.spatial"].distance = types.ModuleType("distance")
        sys.modules["scipy"].spatial = sys.modules["scipy.spatial"]
    sys.path.insert(0, work)
    from bop_toolkit_lib import inout, misc
    return inout, misc


def copy_bop_toolkit(git_dir, work):
    # The library's top-level modules only (the snapshot may lack the large test data beside them).
    listing = subprocess.run(["git", "--git-dir=" + git_dir, "ls-tree", "--name-only", "HEAD", "bop_toolkit_lib/"],
                             stdout=subprocess.PIPE, check=True, text=True).stdout.split()
    os.makedirs(os.path.join(work, "bop_toolkit_lib"))
    for path in [p for p in listing if p.endswith(".py")]:
        source = subprocess.run(["git", "--git-dir=" + git_dir, "show", "HEAD:" + path], stdout=subprocess.PIPE,
                                check=True).stdout
        with open(os.path.join(work, path), "wb") as f:
            f.write(source)


def check_bop(out, scenes, inout, misc):
    for f in ["camera.json", "dataset_info.md", "test_targets_bop19.json", "models/models_info.json"]:
        check(os.path.isfile(os.path.join(out, f)), "missing %s" % f)
    cam = inout.load_cam_params(os.path.join(out, "camera.json"))
    check(cam["im_size"] == (96, 72) and cam["K"].shape == (3, 3), "camera.json: %s" % cam)
    models_info = inout.load_json(os.path.join(out, "models", "models_info.json"), keys_to_int=True)
    check(len(models_info) > 0, "models_info.json is empty")
    for obj_id, info in models_info.items():
        check(os.path.isfile(os.path.join(out, "models", "obj_%06d.ply" % obj_id)), "no model for obj %d" % obj_id)
        check(info["diameter"] > 0, "obj %d: diameter" % obj_id)
        syms = misc.get_symmetry_transformations(info, 0.01)
        symmetric = "symmetries_continuous" in info  # the soup can, marked in every library below
        check((len(syms) > 1) == symmetric, "obj %d: %d symmetry transformations" % (obj_id, len(syms)))
    check(any("symmetries_continuous" in i for i in models_info.values()), "no symmetry in models_info.json")
    targets_expected = []
    for scene_id, (split, name) in enumerate(scenes):
        d = os.path.join(out, split, "%06d" % scene_id)
        scene_gt = inout.load_scene_gt(os.path.join(d, "scene_gt.json"))
        scene_cam = inout.load_scene_camera(os.path.join(d, "scene_camera.json"))
        gt_info = inout.load_json(os.path.join(d, "scene_gt_info.json"), keys_to_int=True)
        check(len(scene_gt) == 3 and sorted(scene_gt) == sorted(scene_cam) == sorted(gt_info),
              "scene %d: image ids of the scene files differ" % scene_id)
        for im_id, gts in scene_gt.items():
            check(scene_cam[im_id]["cam_K"].shape == (3, 3), "scene %d im %d: cam_K" % (scene_id, im_id))
            for f in ["rgb/%06d.png" % im_id, "depth/%06d.png" % im_id]:
                check(os.path.isfile(os.path.join(d, f)), "scene %d: missing %s" % (scene_id, f))
            for gt_id, gt in enumerate(gts):
                check(gt["cam_R_m2c"].shape == (3, 3) and gt["obj_id"] in models_info,
                      "scene %d im %d gt %d" % (scene_id, im_id, gt_id))
                for sub in ["mask", "mask_visib"]:
                    f = os.path.join(d, sub, "%06d_%06d.png" % (im_id, gt_id))
                    check(os.path.isfile(f), "missing %s" % f)
            if split == "test":
                for obj_id, t in inout.get_im_targets(gts, gt_info[im_id], 0.1).items():
                    targets_expected.append({"im_id": im_id, "inst_count": t["inst_count"], "obj_id": obj_id,
                                             "scene_id": scene_id})
        lf = os.path.join(out, "labelfusion", "logs", name)
        check(os.path.isfile(os.path.join(lf, "posegraph.posegraph")), "no LabelFusion log %s" % lf)
        check(os.path.isfile(os.path.join(lf, "images", "0000000001_labels.png")), "no LabelFusion images in %s" % lf)
    targets = inout.load_json(os.path.join(out, "test_targets_bop19.json"))
    key = lambda t: (t["scene_id"], t["im_id"], t["obj_id"])
    check(sorted(targets, key=key) == sorted(targets_expected, key=key) and len(targets) > 0,
          "test_targets_bop19.json differs from get_im_targets: %s vs %s" % (targets, targets_expected))


def check_coco(out, scenes):
    categories = None
    for split in sorted(set(s for s, _ in scenes)):
        path = os.path.join(out, "coco_%s.json" % split)
        with contextlib.redirect_stdout(io.StringIO()):
            gt = COCO(path)
        images, anns = gt.dataset["images"], gt.dataset["annotations"]
        check(len(images) == 3 * sum(1 for s, _ in scenes if s == split), "%s: %d images" % (path, len(images)))
        check(len({i["id"] for i in images}) == len(images), "%s: image ids not unique" % path)
        check(len({a["id"] for a in anns}) == len(anns) and len(anns) > 0, "%s: annotation ids not unique" % path)
        check(all(os.path.isfile(os.path.join(out, i["file_name"])) for i in images), "%s: missing images" % path)
        if categories is None:
            categories = gt.dataset["categories"]
        check(gt.dataset["categories"] == categories, "%s: another category list" % path)
        results = [{"image_id": a["image_id"], "category_id": a["category_id"], "bbox": a["bbox"],
                    "segmentation": a["segmentation"], "score": 1.0} for a in anns]
        for iou_type in ["bbox", "segm"]:
            with contextlib.redirect_stdout(io.StringIO()):
                dt = gt.loadRes(results)
                ev = COCOeval(gt, dt, iou_type)
                ev.evaluate()
                ev.accumulate()
                ev.summarize()
            check(abs(ev.stats[0] - 1.0) < 1e-9, "%s %s: AP %.4f, expected 1.0" % (path, iou_type, ev.stats[0]))
    image_ids = []
    for split in set(s for s, _ in scenes):
        with open(os.path.join(out, "coco_%s.json" % split)) as f:
            image_ids += [i["id"] for i in json.load(f)["images"]]
    check(len(set(image_ids)) == len(image_ids), "image ids repeat across splits")


def main():
    vklabel, data_dir, bop_git, work = sys.argv[1:5]
    data_dir = os.environ.get("VKLABEL_DATA") or data_dir
    models = os.path.join(data_dir, "ycb-models")
    if not os.path.isdir(models):
        print("SKIP: no %s" % models)
        return 0
    if not os.path.isdir(bop_git):
        print("SKIP: no bop_toolkit snapshot at %s" % bop_git)
        return 0
    device = ["--device", os.environ.get("VKLABEL_TEST_DEVICE", "llvmpipe")]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    inout, misc = import_bop_toolkit(bop_git, os.path.join(work, "bop_toolkit"))
    scenes = [("train", "kitchen"), ("val", "office"), ("test", "lab")]
    objects = [["003_cracker_box", "005_tomato_soup_can"], ["005_tomato_soup_can", "025_mug"],
               ["003_cracker_box", "025_mug"]]
    lines = ["scenes:"]
    for k, (split, name) in enumerate(scenes):
        run([vklabel] + device + ["synth", os.path.join(work, name), "--models", models, "--objects"] + objects[k] +
            ["--frames", "3", "--width", "96", "--height", "72", "--seed", str(k + 1)])
        library = os.path.join(work, name, "object_data.yaml")
        with open(library) as f:
            text = f.read()
        with open(library, "w") as f:
            f.write(text.replace("005_tomato_soup_can:\n", "005_tomato_soup_can:\n  symmetry: continuous\n"))
        lines += ["  - path: %s" % name, "    split: %s" % split]
    manifest = os.path.join(work, "manifest.yaml")
    with open(manifest, "w") as f:
        f.write("\n".join(lines) + "\n")
    out = os.path.join(work, "dataset")
    run([vklabel] + device + ["dataset", "build", manifest, "-o", out])
    check_bop(out, scenes, inout, misc)
    check_coco(out, scenes)

    again = run([vklabel] + device + ["dataset", "build", manifest, "-o", out, "--no-render"])
    check("0 scenes added, 0 replaced, 3 kept" in again, "second build did not keep every scene:\n" + again)
    os.remove(os.path.join(out, "val", "000001", "mask_visib", "000001_000000.png"))
    third = run([vklabel] + device + ["dataset", "build", manifest, "-o", out, "--no-render"])
    check("0 scenes added, 1 replaced, 2 kept" in third, "a lost file did not replace its scene only:\n" + third)
    check(os.path.isfile(os.path.join(out, "val", "000001", "mask_visib", "000001_000000.png")), "lost file not back")
    print("dataset checked with bop_toolkit and pycocotools, %d failures" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
