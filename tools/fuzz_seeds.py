#!/usr/bin/env python3
"""Seed inputs for tools/fuzz.sh: small real files from the data folder and made-up ones, one
folder per fuzz target. Targets that serve several readers take a first byte that picks the
reader (tests/fuzz/*.cpp), so each seed is written once per reader it suits."""
import os
import struct
import sys
import zlib

out, data = sys.argv[1], sys.argv[2]


def put(target, name, payload, selector=None):
    os.makedirs(os.path.join(out, target), exist_ok=True)
    if selector is not None:
        payload = bytes([selector]) + payload
    with open(os.path.join(out, target, name), "wb") as f:
        f.write(payload)


def read(rel, limit=None):
    path = os.path.join(data, rel)
    if not os.path.exists(path):
        return None
    with open(path, "rb") as f:
        return f.read() if limit is None else f.read(limit)


vertex = b"property float x\nproperty float y\nproperty float z\n"
put("ply", "ascii.ply", b"ply\nformat ascii 1.0\nelement vertex 3\n" + vertex +
    b"property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 1\n"
    b"property list uchar int vertex_indices\nend_header\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n")
body = struct.pack("<6f", 0, 0, 1, 0, 0, -1) + struct.pack("<6f", 1, 0, 1, 0, 0, -1)
put("ply", "binary.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 2\n" + vertex +
    b"property float nx\nproperty float ny\nproperty float nz\nend_header\n" + body)
put("ply", "big.ply", b"ply\nformat binary_big_endian 1.0\nelement vertex 1\n" + vertex + b"end_header\n" +
    struct.pack(">3f", 0.5, 0.25, 2.0))

for rel, selectors in [("tum-single-frame/TUM_depth.png", [0]), ("ycbv-frames/000001-label.png", [2]),
                       ("7scenes-redkitchen-seq01/frame-000000.depth.png", [0])]:
    b = read(rel)
    if b:
        for s in selectors:
            put("image", os.path.basename(rel) + str(s), b, s)
for rel in ["open3d-rgbd/color/00000.jpg", "7scenes-redkitchen-seq01/frame-000000.color.jpg"]:
    b = read(rel)
    if b and len(b) < 65536:
        put("image", os.path.basename(rel), b, 3)

w, h = 8, 6
depth = zlib.compress(struct.pack("<%dH" % (w * h), *[1000 + i for i in range(w * h)]))
rgb = bytes((i * 7) % 256 for i in range(w * h * 3))
frames = b"".join(struct.pack("<qii", 33333 * k, len(depth), len(rgb)) + depth + rgb for k in range(2))
put("klg", "two.klg", struct.pack("<i", 2) + frames)

put("mesh", "tri.obj", b"mtllib none.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
    b"f 1/1/1 2/2/1 3/3/1\n", 0)
put("mesh", "ascii.stl", b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
    b"endloop\nendfacet\nendsolid t\n", 1)
put("mesh", "binary.stl", b"\0" * 80 + struct.pack("<I", 1) + struct.pack("<12f", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0)
    + b"\0\0", 1)
put("mesh", "tri.vtp", b'<?xml version="1.0"?>\n<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">'
    b'<PolyData><Piece NumberOfPoints="3" NumberOfPolys="1"><Points><DataArray type="Float32" '
    b'NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray></Points><Polys>'
    b'<DataArray type="Int32" Name="connectivity" format="ascii">0 1 2</DataArray>'
    b'<DataArray type="Int32" Name="offsets" format="ascii">3</DataArray></Polys></Piece></PolyData></VTKFile>\n', 2)

put("text_files", "camera.yaml", b"width: 640\nheight: 480\nfx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\n"
    b"depth_units_per_metre: 1000\n", 0)
for rel, sel in [("open3d-rgbd/camera_primesense.json", 1), ("7scenes-redkitchen-seq01/camera-intrinsics.txt", 2),
                 ("tum-trajectories/freiburg1_xyz-groundtruth.txt", 3), ("open3d-rgbd/trajectory.log", 4)]:
    b = read(rel, 4096)
    if b:
        put("text_files", os.path.basename(rel), b, sel)
put("text_files", "objects.yaml", b"objects:\n  - object: box\n    mesh: box.obj\n    class_id: 1\n    instance_id: 1\n"
    b"    T_world_object: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n    fit: {method: icp, rmse_m: 0.001, passed: true}\n", 5)
put("text_files", "object_data.yaml", b"box:\n  mesh: box.obj\n  label: 1\n  scale: 0.001\n  symmetry: continuous\n"
    b"  symmetry_axis: [0, 0, 1]\n", 6)


def png(width, height, rows, idat_parts=1):
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    z = zlib.compress(b"".join(b"\0" + r for r in rows))
    step = -(-len(z) // idat_parts)
    idats = b"".join(chunk(b"IDAT", z[i:i + step]) for i in range(0, len(z), step))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)) + idats +
            chunk(b"IEND", b""))


# render's resume check (io::fileIsComplete): the first byte picks .png, .json, .yaml or another file.
# A PNG's selector with bit 7 set has the target repair its CRCs, so mutations get past them.
for sel in [0, 0x80]:
    put("file_is_complete", "gray.png%d" % sel, png(4, 3, [bytes([16 * y + x for x in range(4)]) for y in range(3)]),
        sel)
    put("file_is_complete", "split.png%d" % sel, png(8, 8, [bytes(range(8 * y, 8 * y + 8)) for y in range(8)], 3),
        sel)
for rel, sel in [("ycbv-frames/000001-label.png", 0), ("ycbv-frames/000001-label.png", 0x80),
                 ("ycbv-frames/000001-meta.json", 1), ("ycbv-frames/000001-box.txt", 3)]:
    b = read(rel)
    if b:
        put("file_is_complete", os.path.basename(rel) + str(sel), b, sel)
put("file_is_complete", "scene_gt.json", b'{"0": [{"cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "obj_id": 2}]}', 1)
put("file_is_complete", "scene.yaml", b"log: log.klg\ncamera: camera.yaml\nobjects: objects.yaml\n", 2)
