"""The label rasteriser (core/render LabelRenderer): made once, renders many frames into arrays."""
from vklabel import _core
from vklabel._arrays import asarray, empty, numpy


class Renderer:
    """mode='labels': class ids, instance ids and depth of the nearest object (the fast path);
    mode='full': also per-object amodal and visible masks and BOP's statistics per object, with
    visibility against a sensor depth when given (what ``vklabel render`` writes).

    intrinsics: dict (width, height, fx, fy, cx, cy), e.g. Scene.intrinsics. batch: frames per GPU
    submission; more frames per render() call keep the GPU busier."""

    def __init__(self, intrinsics, device=None, mode="labels", batch=64, in_flight=3, visibility_delta_m=0.015,
                 raster="auto", cull_closed_meshes=True, threads=0):
        self.device = device if device is not None else _core.Device()
        self._r = _core.Renderer(self.device, dict(intrinsics), mode, batch, in_flight, visibility_delta_m, raster,
                                 cull_closed_meshes, threads)
        self.width, self.height = int(intrinsics["width"]), int(intrinsics["height"])

    @classmethod
    def from_scene(cls, scene, device=None, mode="full", batch=8, **options):
        """A renderer for a Scene with its objects added; the defaults are `vklabel render`'s."""
        r = cls(scene.intrinsics, device=device, mode=mode, batch=batch, **options)
        r._r.add_scene_objects(scene._data)
        return r

    def add_mesh(self, path, scale=None):
        """Loads a mesh (OBJ, PLY, STL, VTP; scale: file units to metres, e.g. 0.001) once; returns its id."""
        return self._r.add_mesh(str(path), scale)

    def set_objects(self, objects):
        """objects: (mesh id, T_world_object (4, 4) float64, class_id, instance_id) per object, or dicts
        with those keys (mesh, T_world_object, class_id, instance_id); ids 1..65535, 0 = background."""
        items = []
        for o in objects:
            if isinstance(o, dict):
                o = (o["mesh"], o["T_world_object"], o["class_id"], o["instance_id"])
            mesh, T, class_id, instance_id = o
            items.append((mesh, _float64(T), class_id, instance_id))
        self._r.set_objects(items)

    @property
    def objects(self):
        return self._r.objects

    @property
    def last_gpu_ms(self):
        """GPU time of the last render() call in milliseconds (0 without timestamps)."""
        return self._r.last_gpu_ms

    def render(self, T_world_camera, sensor_depth=None, masks=False, out=None):
        """Renders one pose (4, 4) or N poses (N, 4, 4) float64. Returns a dict of arrays (N, H, W):
        class_ids and instance_ids uint16 (0 = background), depth float32 metres (0 = none); in
        the full mode also objects (per frame, per object: BOP statistics, T_camera_object) and,
        with masks=True, masks and masks_visib uint8 0/1 (N, objects, H, W). One pose gives
        arrays without the N axis. out: a dict of arrays from an earlier call (same shapes) to
        render into instead of allocating."""
        poses = _float64(T_world_camera)
        shape = tuple(_shape(poses))
        single = shape == (4, 4)
        n = max(1, _count(shape) // 16)  # the library checks the shape: (N, 4, 4), (4, 4) or flat 16 N
        h, w, k = self.height, self.width, self._r.objects
        out = dict(out) if out is not None else {}
        for key, dtype, dims in (("class_ids", "uint16", (n, h, w)), ("instance_ids", "uint16", (n, h, w)),
                                 ("depth", "float32", (n, h, w))) + (
                (("masks", "uint8", (n, k, h, w)), ("masks_visib", "uint8", (n, k, h, w))) if masks else ()):
            if key not in out:
                out[key] = empty(dtype, dims)
        if sensor_depth is not None:
            sensor_depth = _float32(sensor_depth)
        objects = self._r.render(poses, out["class_ids"], out["instance_ids"], out["depth"], sensor_depth,
                                 out.get("masks"), out.get("masks_visib"))
        if objects is not None:
            for frame in objects:
                for o in frame:
                    o["T_camera_object"] = asarray(o["T_camera_object"])
            out["objects"] = objects
        if single and numpy is not None:
            out = {key: v[0] for key, v in out.items()}
        return out


def _float64(a):
    if numpy is not None and not isinstance(a, _core.Array):
        return numpy.ascontiguousarray(a, dtype=numpy.float64)
    return a


def _float32(a):
    if numpy is not None and not isinstance(a, _core.Array):
        return numpy.ascontiguousarray(a, dtype=numpy.float32)
    return a


def _count(shape):
    n = 1
    for s in shape:
        n *= s
    return n


def _shape(a):
    if numpy is not None and isinstance(a, numpy.ndarray):
        return a.shape
    return memoryview(a).shape
