#!/usr/bin/env python3
"""Writes the seed corpora fuzz/corpus/<target>/ (small valid files of every format, and a few
near-misses). Run from the repository root: python3 fuzz/make_seeds.py. The files are committed;
this script documents how they were made."""
import io, json, os, shutil, struct, zipfile, zlib

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def put(target, name, data):
    d = os.path.join(root, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# OBJ
put("obj", "triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
put("obj", "quad_vt_vn.obj", "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "vn 0 0 1\ng q\nusemtl m\nf 1/1/1 2/2/1 3/3/1 4/4/1\n")
put("obj", "negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf -4 -3 -2\nf -4//-1 -2 -1\nvn 1 0 0\n")
put("obj", "tet_mixed.obj", "v 0 0 0 1\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0.5\nf 1/1 3/1 2/1\nf 1 2 4\nf 2 3 4\nf 1 4 3\n")

# OFF
put("off", "triangle.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("off", "quad_color.off", "COFF\n# c\n4 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n0 1 0 9 9 9 255\n4 0 1 2 3 1 0 0\n")
put("off", "normals.off", "NOFF\n3 1 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n")
put("off", "st.off", "STOFF 3 1 0  0 0 0 0 0  1 0 0 1 0  0 1 0 0 1  3 2 1 0\n")

# PLY
put("ply", "ascii.ply", "ply\nformat ascii 1.0\ncomment x\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n0 1 0 0 0 1 0 1\n3 0 1 2\n")


def ply_binary(fmt, endian):
    head = ("ply\nformat %s 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
            "property float tx\nproperty float ty\nproperty float tz\nproperty uchar red\n"
            "element face 2\nproperty list uchar uint vertex_indices\nproperty int flags\n"
            "element edge 1\nproperty int a\nproperty int b\nend_header\n" % fmt).encode()
    body = b""
    for p in [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]:
        body += struct.pack(endian + "6fB", *p, 0, 0, 1, 7)
    body += struct.pack(endian + "B3Ii", 3, 0, 1, 2, 5) + struct.pack(endian + "B3Ii", 3, 0, 2, 3, 6)
    body += struct.pack(endian + "2i", 0, 1)
    return head + body


put("ply", "binary_le.ply", ply_binary("binary_little_endian", "<"))
put("ply", "binary_be.ply", ply_binary("binary_big_endian", ">"))

# glTF: one triangle, positions + normals + uvs + ushort indices, under a node transform.
pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
nor = struct.pack("<9f", 0, 0, 1, 0, 0, 1, 0, 0, 1)
uv = struct.pack("<6f", 0, 0, 1, 0, 0, 1)
idx = struct.pack("<3H", 0, 1, 2) + b"\0\0"
buf = pos + nor + uv + idx


def gltf_doc(uri):
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 36},
             {"buffer": 0, "byteOffset": 72, "byteLength": 24}, {"buffer": 0, "byteOffset": 96, "byteLength": 6}]
    b = {"byteLength": len(buf)}
    if uri:
        b["uri"] = uri
    return {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
            "nodes": [{"children": [1], "translation": [1, 2, 3]}, {"mesh": 0, "rotation": [0, 0, 0.7071, 0.7071], "scale": [2, 2, 2]}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "mode": 4}]}],
            "buffers": [b], "bufferViews": views,
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                          {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
                          {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
                          {"bufferView": 3, "componentType": 5123, "count": 3, "type": "SCALAR"}]}


import base64
put("gltf", "triangle.gltf", json.dumps(gltf_doc("data:application/octet-stream;base64," + base64.b64encode(buf).decode())))
js = json.dumps(gltf_doc(None)).encode()
js += b" " * (-len(js) % 4)
bb = buf + b"\0" * (-len(buf) % 4)
glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(bb)) + struct.pack("<I4s", len(js), b"JSON") + js + \
    struct.pack("<I4s", len(bb), b"BIN\0") + bb
put("gltf", "triangle.glb", glb)
strip = gltf_doc("data:application/octet-stream;base64," + base64.b64encode(buf).decode())
strip["meshes"][0]["primitives"][0]["mode"] = 5
del strip["meshes"][0]["primitives"][0]["indices"]
strip["nodes"] = [{"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1]}]
del strip["scenes"], strip["scene"]
put("gltf", "strip_matrix.gltf", json.dumps(strip))


# Images: PNG (gray+alpha, RGB, 16-bit gray, palette), a tiny EXR (float RGBA, no compression).
def png(w, h, color_type, depth, rows, palette=None):
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    raw = b"".join(b"\0" + r for r in rows)
    out = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, color_type, 0, 0, 0))
    if palette:
        out += chunk(b"PLTE", palette)
    return out + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


put("image", "gray_alpha.png", png(3, 2, 4, 8, [bytes([0, 255, 128, 128, 255, 0]), bytes([10, 20, 30, 40, 50, 60])]))
put("image", "rgb.png", png(2, 2, 2, 8, [bytes(range(6)), bytes(range(6, 12))]))
put("image", "gray16.png", png(2, 1, 0, 16, [struct.pack(">HH", 0, 65535)]))
put("image", "palette.png", png(2, 2, 3, 8, [bytes([0, 1]), bytes([1, 0])], palette=bytes([255, 0, 0, 0, 0, 255])))


def exr(w, h):
    def attr(name, typ, data):
        return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<I", len(data)) + data
    chans = b"".join(c.encode() + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in "ABGR") + b"\0"
    head = struct.pack("<II", 20000630, 2)
    head += attr("channels", "chlist", chans) + attr("compression", "compression", b"\0")
    head += attr("dataWindow", "box2i", struct.pack("<4i", 0, 0, w - 1, h - 1))
    head += attr("displayWindow", "box2i", struct.pack("<4i", 0, 0, w - 1, h - 1))
    head += attr("lineOrder", "lineOrder", b"\0") + attr("pixelAspectRatio", "float", struct.pack("<f", 1))
    head += attr("screenWindowCenter", "v2f", struct.pack("<2f", 0, 0)) + attr("screenWindowWidth", "float", struct.pack("<f", 1))
    head += b"\0"
    lines = []
    for y in range(h):
        data = b"".join(struct.pack("<%df" % w, *[(c + x + y) * 0.25 for x in range(w)]) for c in range(4))
        lines.append(struct.pack("<ii", y, len(data)) + data)
    table_end = len(head) + 8 * h
    offsets, at = [], table_end
    for l in lines:
        offsets.append(at)
        at += len(l)
    return head + b"".join(struct.pack("<Q", o) for o in offsets) + b"".join(lines)


put("image", "rgba.exr", exr(3, 2))
here = os.path.dirname(os.path.abspath(__file__))
shutil.copy(os.path.join(here, "../tests/data/gradient.jpg"), os.path.join(root, "image", "gradient.jpg"))

# Scenes
with open(os.path.join(here, "../examples/bunny_fur.json")) as f:
    put("scene", "bunny_fur.json", f.read())
put("scene", "all_keys.json", json.dumps({
    "description": "every key", "mesh": {"path": "m.obj"},
    "sampling": {"count": 100, "method": "random", "seed": 3},
    "tilt": {"mode": "direction", "direction": [0, 1, 0], "elevation_deg": 45, "jitter_deg": 5, "seed": 4},
    "micropolygons": {"size": 0.05, "aspect": 0.5, "anchor": "base", "switch_deg": 15, "blend_deg": 4,
                      "cull_backfacing": False, "depth_prepass": True},
    "unit": {"path": "u", "select": "blend"}, "pattern": {"thresholds": [0.5], "single_traversal": False, "body_gray": -1},
    "btf": {"path": "b.pbtf", "offset": 0.01, "uv_scale": 2},
    "lights": [{"type": "point", "position": [1, 2, 3], "color": [1, 1, 1]}, {"direction": [0, 1, 0]},
               {"type": "environment", "color": [0.1, 0.1, 0.1], "intensity": 2},
               {"type": "environment", "zenith": [0.1, 0.2, 0.5], "horizon": [0.5, 0.5, 0.5], "ground": [0.1, 0.1, 0.1]},
               {"type": "environment", "image": "sky.hdr", "rotation_deg": 90}],
    "camera": {"projection": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "ortho_height": 2},
    "image": {"width": 64, "height": 48, "background": "transparent"}, "composite": "per_image", "exposure": 1.5}, indent=1))
put("scene", "short.json", '{"mesh": "a.obj", "camera": {"azimuth_deg": 30, "distance": 3}, "image": {"background": [0, 0, 0, 0.5]}}')

# unit.json
for u in ["fur", "fur_aniso"]:
    with open(os.path.join(here, "../data/units", u, "unit.json")) as f:
        put("unit", u + ".json", f.read())
put("unit", "crop.json", json.dumps({"version": 1, "kind": "isotropic", "views": [
    {"image": "a.png", "theta_deg": 90, "root": [0.5, 0.1], "aspect": 0.75, "source": "p.png", "crop": [1, 2, 30, 40]},
    {"image": "b.png", "theta_deg": 10}]}))


# .pbtf (docs/pbtf.md): header, direction tables, description, float16 or float32 table.
def pbtf(views, lights, k, f32, desc=b"seed"):
    values = k * k * len(views) * len(lights) * 3
    tables = b"".join(struct.pack("<2f", t, p) for t, p in views + lights)
    data = b"".join(struct.pack("<f", 0.01 * (i % 50)) if f32 else struct.pack("<e", 0.01 * (i % 50)) for i in range(values))
    payload = tables + desc + data
    head = b"\x89PBTF\r\n\x1a" + struct.pack("<8I", 1, 64, 1 if f32 else 0, len(views), len(lights), k, 3, len(desc))
    head += struct.pack("<Q", len(data)) + struct.pack("<I", zlib.crc32(payload)) + struct.pack("<II", 0, 0)
    head += struct.pack("<I", zlib.crc32(head))
    return head + payload


put("pbtf", "half_k1.pbtf", pbtf([(0, 0), (45, 90)], [(0, 0), (30, 0), (60, 180)], 1, False))
put("pbtf", "float_k2.pbtf", pbtf([(0, 0), (15, 0), (15, 120), (15, 240)], [(0, 0), (45, 0), (45, 180)], 2, True, b""))

# zip: BTF images stored and deflated, a folder entry, a hidden file.
mem = io.BytesIO()
with zipfile.ZipFile(mem, "w") as z:
    z.writestr(zipfile.ZipInfo("set/"), b"")
    z.writestr("set/tl000 pl000 tv000 pv000.png", png(1, 1, 2, 8, [bytes([1, 2, 3])]), compress_type=zipfile.ZIP_STORED)
    z.writestr("set/tl045 pl090 tv000 pv000.png", png(1, 1, 2, 8, [bytes([4, 5, 6])]), compress_type=zipfile.ZIP_DEFLATED)
    z.writestr("set/.DS_Store", b"x" * 20, compress_type=zipfile.ZIP_DEFLATED)
put("zip", "btf_set.zip", mem.getvalue())
mem = io.BytesIO()
with zipfile.ZipFile(mem, "w") as z:
    z.writestr("tv030_pv060/tl015_pl000_tv030_pv060.txt", b"hello hello hello", compress_type=zipfile.ZIP_DEFLATED)
    z.comment = b"a comment"
put("zip", "utia_comment.zip", mem.getvalue())


# .tfx (data/ATTRIBUTION.md): header of 148 bytes, then float32 x, y, z per point.
def tfx(strands, per):
    head = bytearray(148)
    struct.pack_into("<fII", head, 0, 3.0, strands, per)
    struct.pack_into("<I", head, 144, 148)
    pts = b"".join(struct.pack("<3f", s, k * 0.5, 0.25) for s in range(strands) for k in range(per))
    return bytes(head) + pts


put("tfx", "three.tfx", tfx(3, 4))
put("tfx", "zero_length.tfx", tfx(1, 2)[:148] + struct.pack("<6f", 1, 1, 1, 1, 1, 1))


# Radiance .hdr (io/hdr.h): flat pixels, the old (1, 1, 1, n) repeat and the adaptive run-length
# scanlines (a run and literals in each channel).
def hdr(w, h, body, header=b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n"):
    return header + b"\n" + b"-Y %d +X %d\n" % (h, w) + body


put("hdr", "flat.hdr", hdr(2, 2, bytes([128, 64, 32, 129, 0, 0, 0, 0, 255, 255, 255, 140, 10, 20, 30, 100])))
put("hdr", "old_repeat.hdr", hdr(4, 1, bytes([128, 64, 32, 129, 1, 1, 1, 3]), header=b"#?RGBE\n"))
rle_line = bytes([2, 2, 0, 8])
for c in range(4):
    rle_line += bytes([128 + 5, 100 + c, 3, 1, 2, 3])  # a run of 5, then 3 literals
put("hdr", "rle.hdr", hdr(8, 2, rle_line * 2))
