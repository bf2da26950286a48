#!/usr/bin/env python3
"""COCO output of `vklabel render` read with pycocotools (the reference decoder).

Usage: check_coco.py VKLABEL DATA_DIR WORK_DIR. Generates a tiny synthetic scene with
`vklabel synth`, exports it with `vklabel render` (all formats), then checks that every
annotation's RLE decodes (pycocotools) to exactly the BOP mask_visib PNG of that object, that
area and bbox agree with the masks as bop_toolkit's calc_gt_coco.py computes them, and that
every visible object has an annotation; and that the colour and depth PNGs open in PIL with the
right modes, the two formats' depth images agreeing. Exit status 0 when all hold.
"""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
from PIL import Image
from pycocotools import mask as mask_utils
from pycocotools.coco import COCO


def run(cmd):
    res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if res.returncode != 0:
        sys.exit("command failed: %s\n%s" % (" ".join(cmd), res.stdout))


def main():
    vklabel, data_dir, work = sys.argv[1:4]
    data_dir = os.environ.get("VKLABEL_DATA") or data_dir
    models = os.path.join(data_dir, "ycb-models")
    if not os.path.isdir(models):
        print("SKIP: no %s" % models)
        return 0
    device = ["--device", os.environ.get("VKLABEL_TEST_DEVICE", "llvmpipe")]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    scene = os.path.join(work, "scene")
    run([vklabel] + device + ["synth", scene, "--models", models, "--objects", "003_cracker_box",
         "005_tomato_soup_can", "025_mug", "--frames", "4", "--width", "160", "--height", "120", "--seed", "5"])
    run([vklabel] + device + ["render", scene])  # all three formats

    labels = os.path.join(scene, "labels")
    bop_scene = os.path.join(labels, "bop", "train", "000000")
    coco = COCO(os.path.join(labels, "coco", "instances.json"))
    with open(os.path.join(bop_scene, "scene_gt.json")) as f:
        scene_gt = json.load(f)
    with open(os.path.join(bop_scene, "scene_gt_info.json")) as f:
        gt_info = json.load(f)

    failures = []
    checked = 0
    annotated = set()
    for ann in coco.dataset["annotations"]:
        img = coco.imgs[ann["image_id"]]
        im_id = ann["image_id"]
        gt_id = [g["obj_id"] for g in scene_gt[str(im_id)]].index(ann["category_id"])
        annotated.add((im_id, gt_id))
        name = "%06d_%06d.png" % (im_id, gt_id)
        visib = np.array(Image.open(os.path.join(bop_scene, "mask_visib", name))) > 0
        amodal = np.array(Image.open(os.path.join(bop_scene, "mask", name))) > 0
        rle = mask_utils.frPyObjects(ann["segmentation"], img["height"], img["width"])
        decoded = mask_utils.decode(rle).astype(bool)
        what = "annotation %d (image %d, gt %d)" % (ann["id"], im_id, gt_id)
        if not os.path.isfile(os.path.join(labels, "coco", img["file_name"])):
            failures.append("%s: image file %s missing" % (what, img["file_name"]))
        if decoded.shape != visib.shape or not (decoded == visib).all():
            failures.append("%s: RLE differs from mask_visib/%s" % (what, name))
        if not (coco.annToMask(ann).astype(bool) == visib).all():
            failures.append("%s: annToMask differs" % what)
        if ann["area"] != int(visib.sum()) or int(mask_utils.area(rle)) != ann["area"]:
            failures.append("%s: area %d, mask has %d" % (what, ann["area"], visib.sum()))
        # calc_gt_coco.py (amodal): pycoco_utils.bbox_from_binary_mask of the full mask.
        rows, cols = np.where(amodal.any(axis=1))[0], np.where(amodal.any(axis=0))[0]
        bbox = [int(cols[0]), int(rows[0]), int(cols[-1] - cols[0] + 1), int(rows[-1] - rows[0] + 1)]
        if ann["bbox"] != bbox:
            failures.append("%s: bbox %s, amodal mask gives %s" % (what, ann["bbox"], bbox))
        if ann["ignore"] != (gt_info[str(im_id)][gt_id]["visib_fract"] < 0.1) or ann["iscrowd"] != 0:
            failures.append("%s: ignore/iscrowd" % what)
        checked += 1
    for im_id, infos in gt_info.items():
        for gt_id, info in enumerate(infos):
            if info["px_count_visib"] > 0 and (int(im_id), gt_id) not in annotated:
                failures.append("image %s gt %d is visible but has no annotation" % (im_id, gt_id))
    # The photo encoder's PNGs (colour, sensor depth) open in PIL with the right modes, and the two
    # formats' depth images agree (BOP in 0.1 mm, LabelFusion in mm).
    pngs = 0
    for im_id in gt_info:
        i = int(im_id)
        lf = os.path.join(labels, "labelfusion", "images", "%010d" % (i + 1))
        rgb, rgb_lf = Image.open(os.path.join(bop_scene, "rgb", "%06d.png" % i)), Image.open(lf + "_rgb.png")
        colour_labels = Image.open(lf + "_color_labels.png")
        depth_bop = np.array(Image.open(os.path.join(bop_scene, "depth", "%06d.png" % i))).astype(np.int64)
        depth_lf = np.array(Image.open(lf + "_depth.png")).astype(np.int64)
        what = "image %d" % i
        if rgb.mode != "RGB" or rgb_lf.mode != "RGB" or colour_labels.mode != "RGB":
            failures.append("%s: colour PNG modes %s %s %s" % (what, rgb.mode, rgb_lf.mode, colour_labels.mode))
        if not (np.array(rgb) == np.array(rgb_lf)).all() or rgb.size != (160, 120):
            failures.append("%s: BOP and LabelFusion colour differ" % what)
        if depth_bop.shape != (120, 160) or (depth_lf > 0).sum() == 0 or \
                np.abs(depth_bop - 10 * depth_lf).max() > 5:
            failures.append("%s: BOP depth (0.1 mm) and LabelFusion depth (mm) disagree" % what)
        pngs += 5
    for f in failures:
        print("FAIL:", f)
    print("%d annotations checked with pycocotools, %d colour/depth PNGs with PIL, %d failures" %
          (checked, pngs, len(failures)))
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
