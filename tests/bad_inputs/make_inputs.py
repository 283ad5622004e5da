#!/usr/bin/env python3
"""Writes the malformed inputs of tests/bad_inputs/ (run from anywhere; the files are committed,
this script documents how each was made). cases.json says, for each, the command to run on it
and the exact message pelt must give."""
import io, os, struct, zipfile, zlib

here = os.path.dirname(os.path.abspath(__file__))


def put(path, data):
    p = os.path.join(here, path)
    os.makedirs(os.path.dirname(p), exist_ok=True)
    with open(p, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def png(w, h, color_type, depth, rows):
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, color_type, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def png_header_only(w, h):  # an IHDR claiming w x h and no pixel data
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))


def exr(w, h, values, window=None):
    def attr(name, typ, data):
        return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<I", len(data)) + data
    chans = b"".join(c.encode() + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in "AY") + b"\0"
    win = window or (0, 0, w - 1, h - 1)
    head = struct.pack("<II", 20000630, 2) + attr("channels", "chlist", chans) + attr("compression", "compression", b"\0")
    head += attr("dataWindow", "box2i", struct.pack("<4i", *win)) + attr("displayWindow", "box2i", struct.pack("<4i", *win))
    head += attr("lineOrder", "lineOrder", b"\0") + attr("pixelAspectRatio", "float", struct.pack("<f", 1))
    head += attr("screenWindowCenter", "v2f", struct.pack("<2f", 0, 0)) + attr("screenWindowWidth", "float", struct.pack("<f", 1))
    head += b"\0"
    lines = []
    for y in range(h):
        data = struct.pack("<%df" % w, *[1.0] * w) + struct.pack("<%df" % w, *values[y * w:(y + 1) * w])
        lines.append(struct.pack("<ii", y, len(data)) + data)
    at, offs = len(head) + 8 * h, []
    for l in lines:
        offs.append(at)
        at += len(l)
    return head + b"".join(struct.pack("<Q", o) for o in offs) + b"".join(lines)


def unit(folder, views, images):
    import json
    put(folder + "/unit.json", json.dumps({"version": 1, "kind": "isotropic", "views": views}, indent=1) + "\n")
    for name, data in images.items():
        put(folder + "/" + name, data)


ga = png(2, 2, 4, 8, [bytes([100, 255, 50, 128]), bytes([0, 0, 200, 255])])

# Meshes (pelt info)
put("meshes/obj_index_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")
put("meshes/obj_nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
put("meshes/obj_inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1e39 0\nf 1 2 3\n")
put("meshes/obj_bad_number.obj", "v 0 0 0\nv 1 0 zero\nv 0 1 0\nf 1 2 3\n")
put("meshes/obj_truncated.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2")
put("meshes/obj_no_faces.obj", "v 0 0 0\nv 1 0 0\n")
put("meshes/obj_empty.obj", "")
put("meshes/obj_binary_garbage.obj", bytes(range(256)) * 4)
put("meshes/off_wrong_magic.off", "OFX\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("meshes/off_counts_too_large.off", "OFF\n1000000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("meshes/off_truncated.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n")
put("meshes/off_index_out_of_range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n")
put("meshes/ply_wrong_magic.ply", "plx\nformat ascii 1.0\nelement vertex 0\nend_header\n")
put("meshes/ply_no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n")
put("meshes/ply_huge_count.ply", "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
head = ("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n").encode()
verts = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
put("meshes/ply_truncated_binary.ply", head + verts[:20])
put("meshes/ply_index_out_of_range.ply", head + verts + struct.pack("<B3i", 3, 0, 1, 5))
put("meshes/ply_nan.ply", head + struct.pack("<9f", 0, 0, 0, float("nan"), 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 2))
put("meshes/gltf_not_json.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [\n")
put("meshes/gltf_wrong_type.gltf", '{"asset": {"version": "2.0"}, "meshes": {"primitives": []}}')
put("meshes/gltf_missing_buffer.gltf",
    '{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],'
    ' "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],'
    ' "bufferViews": [{"buffer": 0, "byteLength": 36}], "buffers": [{"byteLength": 36, "uri": "missing.bin"}]}')
put("meshes/gltf_accessor_overruns.gltf",
    '{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],'
    ' "accessors": [{"bufferView": 0, "componentType": 5126, "count": 1000000000, "type": "VEC3"}],'
    ' "bufferViews": [{"buffer": 0, "byteLength": 36}],'
    ' "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,' +
    __import__("base64").b64encode(verts).decode() + '"}]}')
put("meshes/glb_truncated.glb", struct.pack("<4sII", b"glTF", 2, 4000) + b"\0" * 20)
put("meshes/mesh.xyz", "0 0 0\n1 0 0\n0 1 0\n")
put("meshes/a_file", "not a folder\n")

# Material units (pelt unit info): images, JSON, files
unit("units/huge_png", [{"image": "huge.png", "theta_deg": 90}], {"huge.png": png_header_only(1000000000, 1000000000)})
unit("units/large_png", [{"image": "large.png", "theta_deg": 90}], {"large.png": png_header_only(60000, 60000)})
unit("units/truncated_png", [{"image": "cut.png", "theta_deg": 90}], {"cut.png": ga[:40]})
unit("units/not_an_image", [{"image": "text.png", "theta_deg": 90}], {"text.png": "hello, I am not a PNG\n"})
unit("units/no_alpha", [{"image": "rgb.png", "theta_deg": 90}], {"rgb.png": png(1, 1, 2, 8, [bytes([1, 2, 3])])})
unit("units/exr_nan", [{"image": "nan.exr", "theta_deg": 90}], {"nan.exr": exr(2, 1, [0.5, float("nan")])})
unit("units/exr_huge_window", [{"image": "huge.exr", "theta_deg": 90}],
     {"huge.exr": exr(2, 1, [0.5, 0.5], window=(0, 0, 1999999999, 1999999999))})
unit("units/missing_image", [{"image": "gone.png", "theta_deg": 90}], {})
unit("units/image_is_folder", [{"image": "sub", "theta_deg": 90}], {"sub/keep.png": ga})
unit("units/theta_out_of_range", [{"image": "a.png", "theta_deg": 270}], {"a.png": ga})
unit("units/theta_wrong_type", [{"image": "a.png", "theta_deg": "ninety"}], {"a.png": ga})
unit("units/unknown_key", [{"image": "a.png", "theta_deg": 90, "thetta": 3}], {"a.png": ga})
unit("units/duplicate_view", [{"image": "a.png", "theta_deg": 90}, {"image": "a.png", "theta_deg": 90.0}], {"a.png": ga})
put("units/bad_json/unit.json", '{"version": 1, "kind": "isotropic", "views": [{"image": "a.png",, "theta_deg": 90}]}\n')
put("units/bad_json/a.png", ga)
put("units/not_object/unit.json", '[{"image": "a.png"}]\n')
put("units/number_overflow/unit.json", '{"version": 1, "kind": "isotropic", "views": [{"image": "a.png", "theta_deg": 1e999}]}\n')
put("units/version_2/unit.json", '{"version": 2, "kind": "isotropic", "views": []}\n')
put("units/deeply_nested/unit.json", '{"version": 1, "kind": ' + "[" * 100000 + "]" * 100000 + "}\n")
os.makedirs(os.path.join(here, "units/empty_folder"), exist_ok=True)
put("units/empty_folder/.keep", "")


# .pbtf (pelt btf info)
def pbtf(views, lights, k, values=None, desc=b"", fix_crc=True, version=1):
    n = k * k * len(views) * len(lights) * 3
    vals = values or [0.25] * n
    tables = b"".join(struct.pack("<2f", t, p) for t, p in views + lights)
    data = b"".join(struct.pack("<f", v) for v in vals)
    payload = tables + desc + data
    head = b"\x89PBTF\r\n\x1a" + struct.pack("<8I", version, 64, 1, len(views), len(lights), k, 3, len(desc))
    head += struct.pack("<Q", len(data)) + struct.pack("<I", zlib.crc32(payload)) + struct.pack("<II", 0, 0)
    head += struct.pack("<I", zlib.crc32(head))
    return head + payload


good = pbtf([(0, 0), (45, 0)], [(0, 0), (60, 90)], 1)
put("pbtf/wrong_magic.pbtf", b"\x89PNG\r\n\x1a\n" + good[8:])
put("pbtf/truncated_header.pbtf", good[:40])
put("pbtf/truncated_data.pbtf", good[:-10])
put("pbtf/trailing_bytes.pbtf", good + b"\0\0\0\0")
bad = bytearray(good)
bad[-1] ^= 0x40
put("pbtf/bad_data_crc.pbtf", bytes(bad))
bad = bytearray(good)
bad[20] = 9  # view count changed, header CRC not
put("pbtf/bad_header_crc.pbtf", bytes(bad))
put("pbtf/version_9.pbtf", pbtf([(0, 0)], [(0, 0)], 1, version=9))
# absurd K with consistent CRCs: K = 100000 and a data size to match, but no data
head = b"\x89PBTF\r\n\x1a" + struct.pack("<8I", 1, 64, 1, 1, 1, 100000, 3, 0) + struct.pack("<Q", 100000 * 100000 * 12)
head += struct.pack("<I", zlib.crc32(b"")) + struct.pack("<II", 0, 0)
put("pbtf/absurd_k.pbtf", head + struct.pack("<I", zlib.crc32(head)))
put("pbtf/nan_value.pbtf", pbtf([(0, 0), (45, 0)], [(0, 0), (60, 90)], 1, values=[0.25] * 5 + [float("nan")] + [0.25] * 6))
put("pbtf/direction_out_of_range.pbtf", pbtf([(0, 0), (95, 0)], [(0, 0), (60, 90)], 1))
put("pbtf/duplicate_direction.pbtf", pbtf([(0, 0), (0, 90)], [(0, 0), (60, 90)], 1))
put("pbtf/empty.pbtf", b"")

# BTF image sets (pelt btf import SOURCE -o OUT)
px = png(2, 2, 2, 8, [bytes(range(6)), bytes(range(6, 12))])
px3 = png(3, 2, 2, 8, [bytes(range(9)), bytes(range(9, 18))])
for l in ["tl000 pl000", "tl045 pl000"]:
    for v in ["tv000 pv000", "tv030 pv090"]:
        if (l, v) != ("tl045 pl000", "tv030 pv090"):
            put("btf/incomplete/%s %s.png" % (l, v), px)
put("btf/bad_name/tl000 pl000 tv000 pv000.png", px)
put("btf/bad_name/tl000 pl000 tv000.png", px)
put("btf/mismatched_sizes/tl000 pl000 tv000 pv000.png", px)
put("btf/mismatched_sizes/tl045 pl000 tv000 pv000.png", px3)
put("btf/bad_image/tl000 pl000 tv000 pv000.png", px)
put("btf/bad_image/tl045 pl000 tv000 pv000.png", px[:30])
put("btf/elevation_95/tl000 pl000 tv095 pv000.png", px)  # views stop at 90 (lights may go to 150)
put("btf/no_images/readme.txt", "nothing here\n")
mem = io.BytesIO()
with zipfile.ZipFile(mem, "w") as z:  # fixed dates, so the files come out the same every time
    for name in ["tl000 pl000 tv000 pv000.png", "tl045 pl000 tv000 pv000.png"]:
        z.writestr(zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0)), px, compress_type=zipfile.ZIP_DEFLATED)
good_zip = mem.getvalue()
put("btf/not_a_zip.zip", "PK but not really a zip archive\n")
put("btf/truncated.zip", good_zip[: len(good_zip) // 2])
bad = bytearray(good_zip)
bad[60] ^= 0xff  # inside the first entry's deflate data
put("btf/damaged_entry.zip", bytes(bad))
eocd = good_zip.rfind(b"PK\x05\x06")
bad = bytearray(good_zip)
struct.pack_into("<I", bad, eocd + 16, 0x7fffff00)  # central directory offset past the end
put("btf/directory_outside.zip", bytes(bad))


# .tfx (pelt strands info)
def tfx(strands, per, version=3.0, offset=148, pts=None):
    head = bytearray(148)
    struct.pack_into("<fII", head, 0, version, strands, per)
    struct.pack_into("<I", head, 144, offset)
    if pts is None:
        pts = [(s, k, 0) for s in range(strands) for k in range(per)]
    return bytes(head) + b"".join(struct.pack("<3f", *p) for p in pts)


put("tfx/truncated_header.tfx", tfx(2, 4)[:100])
put("tfx/wrong_version.tfx", tfx(2, 4, version=7.0))
put("tfx/text.tfx", "this is not a TressFX file, it is text that goes on long enough to fill a header" * 3)
put("tfx/counts_exceed_file.tfx", tfx(2, 4)[:4] + struct.pack("<I", 3000000000) + tfx(2, 4)[8:])
put("tfx/offset_outside.tfx", tfx(2, 4, offset=100000))
put("tfx/truncated_points.tfx", tfx(2, 4)[:-7])
put("tfx/trailing_bytes.tfx", tfx(2, 4) + b"\0" * 24)
put("tfx/nan_point.tfx", tfx(2, 4, pts=[(0, 0, 0)] * 5 + [(0, float("nan"), 0)] + [(0, 0, 0)] * 2))
put("tfx/one_point_strands.tfx", tfx(2, 1))

# Scenes (pelt render, pelt sample): paths relative to the scene file, so ../../../data/ is data/.
import json as _json


def scene(name, doc):
    put("scenes/" + name, doc if isinstance(doc, str) else _json.dumps(doc, indent=1) + "\n")


sphere = "../../../data/meshes/sphere.obj"
fur = "../../../data/units/fur"
scene("not_json.json", '{"mesh": "%s", "sampling": {"count": 10,}}\n' % sphere)
scene("not_object.json", "[1, 2, 3]\n")
scene("count_wrong_type.json", {"mesh": sphere, "sampling": {"count": "many"}})
scene("count_negative.json", {"mesh": sphere, "sampling": {"count": -5}})
scene("count_too_large_for_parser.json", {"mesh": sphere, "sampling": {"count": 2 ** 41}})
scene("count_2e40_render.json", {"mesh": sphere, "unit": {"path": fur}, "sampling": {"count": 2 ** 40, "method": "random"}})
scene("count_2e40_blue_noise.json", {"mesh": sphere, "unit": {"path": fur}, "sampling": {"count": 2 ** 40}})
scene("unknown_key.json", {"mesh": sphere, "camera": {"fov": 40}})
scene("nan_literal.json", '{"mesh": "%s", "exposure": NaN}\n' % sphere)
scene("number_overflow.json", '{"mesh": "%s", "exposure": 1e400}\n' % sphere)
scene("missing_mesh.json", {"mesh": "no_such_mesh.obj"})
scene("mesh_is_folder.json", {"mesh": "."})
scene("bad_mesh.json", {"mesh": "../meshes/obj_nan.obj"})
scene("missing_unit.json", {"mesh": sphere, "unit": {"path": "no_such_unit"}})
scene("bad_unit.json", {"mesh": sphere, "unit": {"path": "../units/truncated_png"}})
scene("bad_btf.json", {"mesh": sphere, "btf": {"path": "../pbtf/bad_data_crc.pbtf"}})
scene("zero_direction.json", {"mesh": sphere, "tilt": {"mode": "direction", "direction": [0, 0, 0]}})
scene("eye_on_target.json", {"mesh": sphere, "camera": {"eye": [1, 1, 1], "target": [1, 1, 1]}})
scene("image_too_wide.json", {"mesh": sphere, "image": {"width": 100000}})
scene("deeply_nested.json", '{"mesh": ' + "[" * 100000 + "]" * 100000 + "}\n")
scene("empty.json", "")
scene("valid.json", {"mesh": sphere, "sampling": {"count": 50}, "image": {"width": 32, "height": 32}})
put("scenes/valid_scene_named.png", _json.dumps({"mesh": sphere, "image": {"width": 32, "height": 32}}) + "\n")

# An EXR whose channel list claims 16 MiB in a file of 300 bytes (OpenEXR would allocate it first).
bad = bytearray(exr(2, 1, [0.5, 0.5]))
struct.pack_into("<I", bad, 8 + len("channels\0chlist\0"), 1 << 24)
unit("units/exr_attribute_overrun", [{"image": "overrun.exr", "theta_deg": 90}], {"overrun.exr": bytes(bad)})

# Bytes from binary files never reach a message raw (issue 16): a "PLY" of random bytes (fixed:
# SHA-256 chained from a seed) and a PLY header line holding a terminal escape and binary bytes.
import hashlib
noise, block = b"", b"pelt"
while len(noise) < 512:
    block = hashlib.sha256(block).digest()
    noise += block
put("meshes/ply_random_bytes.ply", noise)
put("meshes/ply_binary_header_line.ply", b"ply\nformat ascii 1.0\n\x1b[2J\x00\xff\xfe junk\nend_header\n")
# A huge number where a small one belongs: the message shows it in a few characters.
scene("huge_number.json", '{"mesh": "%s", "camera": {"fov_deg": 1%s}}\n' % (sphere, "0" * 300))
scene("unknown_key_near.json", {"mesh": sphere, "sampling": {"cuont": 10}})
# A direction of 3e38 degrees: as a number, not its 39 digits.
put("pbtf/direction_huge.pbtf", pbtf([(0, 0), (3e38, 0)], [(0, 0), (60, 90)], 1))

# Radiance .hdr environment images (io/hdr.h), each read through a scene's environment entry.
def hdr(w, h, pixels=None, resolution=None, header=b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n"):
    res = resolution if resolution is not None else b"-Y %d +X %d\n" % (h, w)
    body = pixels if pixels is not None else bytes([128, 64, 32, 129]) * (w * h)
    return header + b"\n" + res + body


def env_scene(name, image):
    scene(name, {"mesh": sphere, "lights": [{"type": "environment", "image": image}],
                 "image": {"width": 32, "height": 32}})


put("env/truncated.hdr", hdr(4, 4, bytes([128, 64, 32, 129]) * 7))
put("env/bad_signature.hdr", b"#?PICTURE\n\n-Y 1 +X 1\n\x80\x80\x80\x81")
put("env/flipped.hdr", hdr(2, 2, resolution=b"+Y 2 +X 2\n"))
put("env/xyze.hdr", hdr(2, 2, header=b"#?RADIANCE\nFORMAT=32-bit_rle_xyze\n"))
put("env/huge.hdr", hdr(1, 1, resolution=b"-Y 100000 +X 100000\n"))
# An adaptive run-length scanline of 8 pixels whose first run claims 100.
put("env/run_overrun.hdr", hdr(8, 1, bytes([2, 2, 0, 8, 128 + 100, 7])))
for n in ["truncated", "bad_signature", "flipped", "xyze", "huge", "run_overrun"]:
    env_scene("env_%s.json" % n, "../env/%s.hdr" % n)
env_scene("env_missing_image.json", "../env/no_such.hdr")
scene("env_color_and_sky.json", {"mesh": sphere, "lights": [
    {"type": "environment", "color": [0.1, 0.1, 0.1], "zenith": [0.2, 0.3, 0.5]}]})
scene("env_direction.json", {"mesh": sphere, "lights": [{"type": "environment", "direction": [0, 1, 0]}]})
