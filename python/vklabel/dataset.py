"""Exported datasets as PyTorch-style datasets (__len__, __getitem__ -> dict of numpy arrays),
without a torch dependency: wrap one in torch.utils.data.DataLoader as it is. Images are read
by the library's PNG / JPEG readers; numpy is needed."""
import json
import os

from vklabel import _core
from vklabel._arrays import need_numpy


class BopDataset:
    """A BOP dataset (bop_toolkit's format: docs/export.md) as `vklabel render` (SCENE/labels/bop)
    or `vklabel dataset build` (OUT/bop) writes it: every image of `split` in every scene folder.

    Item: scene_id, image_id, rgb (H, W, 3) uint8, depth (H, W) float32 metres (0 = invalid),
    K (3, 3), obj_ids (n,), T_camera_object (n, 4, 4) metres, and, where scene_gt_info.json has
    them, visib_fract (n,), px_count_visib (n,), bbox_obj and bbox_visib (n, 4); with masks=True,
    masks and masks_visib (n, H, W) uint8 0/1 (n: objects of the image, in scene_gt order)."""

    def __init__(self, root, split="train", masks=True):
        self.np = need_numpy("BopDataset")
        self.root, self.split, self.masks = os.fspath(root), split, masks
        split_dir = os.path.join(self.root, split)
        if not os.path.isdir(split_dir):
            raise FileNotFoundError(f"{split_dir}: no '{split}' split in the BOP dataset {self.root} "
                                    "(give the folder that holds train/, val/ or test/)")
        self._scenes, self._items = [], []
        for name in sorted(os.listdir(split_dir)):
            folder = os.path.join(split_dir, name)
            if not (name.isdigit() and os.path.isfile(os.path.join(folder, "scene_gt.json"))):
                continue
            scene = {"id": int(name), "folder": folder}
            for key in ("scene_gt", "scene_camera", "scene_gt_info"):
                path = os.path.join(folder, key + ".json")
                scene[key] = _read_json(path) if os.path.isfile(path) else {}
            for image_id in sorted(scene["scene_gt"], key=int):
                if image_id not in scene["scene_camera"]:
                    raise ValueError(f"{folder}/scene_camera.json: no camera for image {image_id} of scene_gt.json")
                self._items.append((len(self._scenes), image_id))
            self._scenes.append(scene)

    def __len__(self):
        return len(self._items)

    def __getitem__(self, index):
        np = self.np
        if not -len(self) <= index < len(self):
            raise IndexError(f"index {index} of a dataset of {len(self)} images")
        scene_index, image_id = self._items[index]
        scene = self._scenes[scene_index]
        folder, im = scene["folder"], int(image_id)
        camera, gts = scene["scene_camera"][image_id], scene["scene_gt"][image_id]
        depth_scale_mm = float(camera.get("depth_scale", 1.0))
        item = {
            "scene_id": scene["id"],
            "image_id": im,
            "rgb": np.asarray(_core.read_color(_image(folder, "rgb", f"{im:06d}"))),
            "depth": np.asarray(_core.read_png_u16(_image(folder, "depth", f"{im:06d}"))).astype(np.float32)
            * np.float32(depth_scale_mm / 1000.0),
            "K": np.asarray(camera["cam_K"], dtype=np.float64).reshape(3, 3),
            "obj_ids": np.asarray([g["obj_id"] for g in gts], dtype=np.int64),
            "T_camera_object": np.stack([_pose(np, g) for g in gts]) if gts else np.zeros((0, 4, 4)),
        }
        info = scene["scene_gt_info"].get(image_id)
        if info is not None:
            item["visib_fract"] = np.asarray([i["visib_fract"] for i in info], dtype=np.float64)
            item["px_count_visib"] = np.asarray([i["px_count_visib"] for i in info], dtype=np.int64)
            item["bbox_obj"] = np.asarray([i["bbox_obj"] for i in info], dtype=np.int64).reshape(-1, 4)
            item["bbox_visib"] = np.asarray([i["bbox_visib"] for i in info], dtype=np.int64).reshape(-1, 4)
        if self.masks:
            h, w = item["depth"].shape
            for key, sub in (("masks", "mask"), ("masks_visib", "mask_visib")):
                item[key] = np.stack([
                    np.asarray(_core.read_png_gray8(os.path.join(folder, sub, f"{im:06d}_{g:06d}.png"))) // 255
                    for g in range(len(gts))]) if gts else np.zeros((0, h, w), np.uint8)
        return item


class LabelFusionDataset:
    """LabelFusion's layout of one log (docs/export.md) as `vklabel render` writes it
    (SCENE/labels/labelfusion): images/NNNNNNNNNN_{rgb,depth,labels}.png and _poses.yaml.

    Item: index (the log frame, 0-based), rgb (H, W, 3) uint8, depth (H, W) float32 metres,
    labels (H, W) uint8 class ids (0 = background), objects: per object in the image, name,
    label, num_pixels and T_camera_object (4, 4) metres. Needs PyYAML (python3-yaml)."""

    def __init__(self, root):
        self.np = need_numpy("LabelFusionDataset")
        self.root = os.fspath(root)
        self.images = os.path.join(self.root, "images")
        if not os.path.isdir(self.images):
            raise FileNotFoundError(f"{self.images}: not a LabelFusion log folder (expected images/ with "
                                    "NNNNNNNNNN_labels.png files)")
        self._numbers = sorted(name[:-len("_labels.png")] for name in os.listdir(self.images)
                               if name.endswith("_labels.png") and not name.endswith("_color_labels.png"))

    def __len__(self):
        return len(self._numbers)

    def __getitem__(self, index):
        import yaml
        np = self.np
        if not -len(self) <= index < len(self):
            raise IndexError(f"index {index} of a dataset of {len(self)} images")
        base = os.path.join(self.images, self._numbers[index])
        with open(base + "_poses.yaml") as f:
            poses = yaml.safe_load(f) or {}
        objects = []
        for name, o in poses.items():
            (x, y, z), (qw, qx, qy, qz) = o["pose"]
            T = np.eye(4)
            T[:3, :3] = _rotation(np, qw, qx, qy, qz)
            T[:3, 3] = (x, y, z)
            objects.append({"name": name, "label": int(o["label"]), "num_pixels": int(o["num_pixels"]),
                            "T_camera_object": T})
        return {
            "index": int(self._numbers[index]) - 1,
            "rgb": np.asarray(_core.read_color(base + "_rgb.png")),
            "depth": np.asarray(_core.read_png_u16(base + "_depth.png")).astype(np.float32) / np.float32(1000.0),
            "labels": np.asarray(_core.read_png_gray8(base + "_labels.png")),
            "objects": objects,
        }


def _read_json(path):
    with open(path) as f:
        try:
            return json.load(f)
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: not valid JSON ({e})") from None


def _image(folder, sub, stem):
    for ext in (".png", ".jpg"):
        path = os.path.join(folder, sub, stem + ext)
        if os.path.isfile(path):
            return path
    raise FileNotFoundError(f"{os.path.join(folder, sub, stem)}.png: missing (nor .jpg)")


def _pose(np, gt):
    T = np.eye(4)
    T[:3, :3] = np.asarray(gt["cam_R_m2c"], dtype=np.float64).reshape(3, 3)
    T[:3, 3] = np.asarray(gt["cam_t_m2c"], dtype=np.float64) / 1000.0  # BOP stores millimetres
    return T


def _rotation(np, w, x, y, z):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
