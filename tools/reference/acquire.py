"""Virtual acquisition with Blender's Cycles: a material unit and a BTF image set from strands.

    blender -b --factory-startup --python tools/reference/acquire.py -- \
        --material fur|carpet|towel [--unit-out DIR] [--btf-out DIR] [--seed N] \
        [--unit-angles 160,130,90,40,10] [--unit-light furnace|in-fur|key] [--unit-size 128] [--btf-size 32] [--samples N]

Called by `pelt acquire` (apps/pelt/cmd_acquire.cpp), which checks the outputs first.

Unit (--unit-out): one tuft of grooms.py (the tuft the references plant at every sampling point)
in its tilt frame (x = r, y = s, z = t), photographed orthographically at each angle theta
(phi = 90, as `pelt unit synth` does) with one scale for every view (grooms.unit_extent); the
tilt axis points up each image (docs/units.md). Lit by a key light from the normal side towards
the tips, a weaker light from the eye and a constant environment; the film is transparent, so
the matte is Cycles' exact coverage. Gray = Rec. 709 luminance of the linear colour, scaled once
per unit to a mean of 0.6 over the covered pixels (as unit synth), sRGB-encoded; alpha linear.

BTF (--btf-out): a square patch of the material one period wide (tufts on a jittered grid,
tilted towards +x at the preset's elevation, turned and scaled as make_patch), drawn with its
periodic copies around it over an opaque base, seen orthographically from each UBO2003 view
(theta 0..75, 81 directions). One render per view: every light direction is a sun in its own
Cycles light group, so each group's pass is the image under that light alone. The lights are
the UBO2003 directions plus a ring at theta 85 and one at 90 (grazing), 24 azimuths each. Each
pass is rectified onto the base plane (pixel (i, j) = what is seen along -view through the base
point ((i+0.5)/N, 1-(j+0.5)/N) of the period), written as an sRGB PNG named
`tl015 pl000 tv030 pv060.png` for `pelt btf import`.
"""

import argparse
import json
import math
import os
import struct
import sys
import time
import zlib

import bpy
import numpy as np
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import grooms  # noqa: E402
import render_reference as rr  # noqa: E402

# The patch is built from the description the reference grooms have (tools/reference/scenes):
# the grooms' own tuft model (grooms.TUFTS with its defaults: 48 hairs a fur lock, 26 fibres a
# carpet ply, 13 a towel ply), their tilt elevation, and their density in tufts per strand length
# (tufts per area x the strand length squared, square-rooted: bunny 2.2, cat 3.0, carpet plane
# 4.4, carpet sphere 3.9, towel 2.9).
ELEVATION = {"fur": 30.0, "carpet": 90.0, "towel": 70.0}
DENSITY = {"fur": 2.6, "carpet": 4.2, "towel": 2.9}  # tufts per strand length
# Tufts a side of one period (the period is TUFTS_A_SIDE / density strand lengths).
TUFTS_A_SIDE = 6
# The strand length in Blender units. Cycles' hair is not scale-invariant: the same patch of
# carpet under the same light and view measured a luminance of 0.135 with strands 1 unit long,
# 0.161 at 0.2 units and 0.164 at 0.04 (the reference grooms' strands are 0.03-0.05 units long,
# and a Cycles render of the reference groom's own strands there gives 0.163). So the patch is
# made at the grooms' size.
STRAND_LENGTH = 0.04


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="acquire.py")
    ap.add_argument("--material", required=True, choices=["fur", "carpet", "towel"])
    ap.add_argument("--unit-out")
    ap.add_argument("--btf-out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--unit-angles", default="160,130,90,40,10")
    ap.add_argument("--unit-size", type=int, default=128)
    ap.add_argument("--btf-size", type=int, default=32)
    ap.add_argument("--samples", type=int, default=0)
    ap.add_argument("--views", type=int, default=0, help="only the first N views (a quick test)")
    ap.add_argument("--unit-light", choices=["furnace", "in-fur", "key"], default="furnace",
                    help="the unit lighting: a white environment only; the same with the lock among its "
                    "neighbours and over the skin, both unseen by the camera (the light a lock gets inside "
                    "the fur); or a key sun and a sun at the eye")
    ap.add_argument("--density", type=float, default=0.0, help="tufts per strand length (default: the grooms')")
    ap.add_argument("--elevation", type=float, default=-1.0, help="tilt elevation, degrees (default: the grooms')")
    ap.add_argument("--strand-length", type=float, default=STRAND_LENGTH, help="in Blender units")
    ap.add_argument("--format", choices=["exr", "png"], default="exr",
                    help="BTF images: linear float EXR (default: no clipping, no quantisation) or sRGB PNG")
    return ap.parse_args(argv)


# ---- small image helpers (no numpy image libraries in Blender's Python) ----

def srgb_encode(x):
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def write_png(path, pixels):
    """pixels: [H, W, C] uint8, top row first; C = 2 (gray + alpha) or 3 (RGB)."""
    h, w, c = pixels.shape
    color_type = {2: 4, 3: 2, 4: 6}[c]
    raw = b"".join(b"\x00" + pixels[j].tobytes() for j in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(png)
    os.replace(tmp, path)


def read_exr(path):
    """[H, W, 4] linear float, top row first (Blender's pixels are bottom-up)."""
    img = bpy.data.images.load(path)
    w, h = img.size
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    return px.reshape(h, w, 4)[::-1]


# ---- scene set-up ----

def base_render(samples, width, height):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    cam = {"width": width, "height": height}
    rr.setup_render(None, cam, samples, 0)
    s = bpy.context.scene
    s.render.image_settings.file_format = "OPEN_EXR"
    s.render.image_settings.color_depth = "32"
    s.render.image_settings.color_mode = "RGBA"
    s.cycles.adaptive_threshold = 0.01
    s.cycles.pixel_filter_type = "BOX"
    s.cycles.filter_width = 1.0
    return s


def ortho_camera(view, up, center, height, aspect):
    data = bpy.data.cameras.new("cam")
    data.type = "ORTHO"
    data.sensor_fit = "VERTICAL" if aspect <= 1 else "HORIZONTAL"
    data.ortho_scale = height if aspect <= 1 else height * aspect
    view, up = Vector(view).normalized(), Vector(up)
    up = (up - up.dot(view) * view).normalized()
    right = up.cross(view)
    dist = 50.0
    eye = Vector(center) + view * dist
    data.clip_start, data.clip_end = 0.01, 2 * dist
    obj = bpy.data.objects.new("cam", data)
    obj.matrix_world = Matrix(((right.x, up.x, view.x, eye.x), (right.y, up.y, view.y, eye.y),
                               (right.z, up.z, view.z, eye.z), (0, 0, 0, 1)))
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.scene.camera = obj
    return obj, right, up


def sun(name, direction, strength, group=None):
    data = bpy.data.lights.new(name, "SUN")
    data.angle = math.radians(0.5)
    data.energy = rr.EXPOSURE * strength
    obj = bpy.data.objects.new(name, data)
    obj.rotation_euler = Vector(direction).normalized().to_track_quat("Z", "Y").to_euler()
    if group:
        obj.lightgroup = group
    bpy.context.scene.collection.objects.link(obj)
    return obj


def world(strength):
    w = bpy.data.worlds.new("env")
    w.use_nodes = True
    w.node_tree.nodes["Background"].inputs["Strength"].default_value = strength
    bpy.context.scene.world = w


# ---- the unit ----

def add_unit_surroundings(a, preset):
    """The lock's neighbours and the skin under it, in the unit's tilt frame (strand units), for
    --unit-light in-fur: tufts planted around the lock as the BTF patch plants them (its density
    and elevation, the lock's own cell left empty) and the base plane through its root, both
    invisible to the camera. They cast shadows and scatter light, so the lock's roots and the
    strands deep among its neighbours get what they get inside the fur, and the unit's gray holds
    the fur's depth (bright tips, dark roots) that a lone lock under a white sky lacks; its
    matte stays the lock's alone (in the fur the neighbours in front are other micropolygons)."""
    density = a.density or DENSITY[preset]
    elevation = a.elevation if a.elevation >= 0 else ELEVATION[preset]
    m = int(math.ceil(1.5 * density))  # neighbours within 1.5 strand lengths each way
    jj, ii = np.divmod(np.arange((2 * m + 1) ** 2), 2 * m + 1)
    keep = (ii != m) | (jj != m)
    rng = np.random.default_rng(a.seed + 1000)
    pts, rad, alb = grooms.TUFTS[preset](rng, int(keep.sum()))
    x0, y0 = (ii[keep] - m) / density, (jj[keep] - m) / density
    world_pts, rad = place_tufts(preset, rng, pts, rad, x0, y0, 0.7 / density, elevation)
    # Patch frame -> the lock's tilt frame (x = r, y = s, z = t).
    r, s, t = tilt_frame(elevation)
    local = np.stack([world_pts @ r, world_pts @ s, world_pts @ t], -1)
    rr.add_strands(local, rad, alb.reshape(-1, 3), rr.hair_material(preset)).visible_camera = False
    big = 4.0
    quad = [np.array([u, v, 0.0]) for u, v in ((-big, -big), (big, -big), (big, big), (-big, big))]
    verts = [tuple(float(c) for c in (q @ r, q @ s, q @ t)) for q in quad]
    skin = bpy.data.meshes.new("skin")
    skin.from_pydata(verts, [], [(0, 1, 2, 3)])
    skin.materials.append(rr.diffuse_material("skin", tuple(0.5 * np.asarray(grooms.BASE_ALBEDO[preset]))))
    obj = bpy.data.objects.new("skin", skin)
    obj.visible_camera = False
    bpy.context.scene.collection.objects.link(obj)


def acquire_unit(a):
    preset = a.material
    thetas = [float(t) for t in a.unit_angles.split(",")]
    pts, rad, alb = grooms.TUFTS[preset](np.random.default_rng(a.seed), 1)
    pts, rad, alb = pts[0], rad[0], alb[0]
    height = grooms.unit_extent(preset, thetas, a.unit_size)
    half_width, mids = 0.0, []
    for th in thetas:
        t = math.radians(th)
        up = np.array([0.0, -math.cos(t), math.sin(t)])
        right = np.array([-1.0, 0.0, 0.0])
        y = pts.reshape(-1, 3) @ up
        mids.append(0.5 * (y.min() + y.max()))
        half_width = max(half_width, np.abs(pts.reshape(-1, 3) @ right).max())
    half_width = (half_width + rad.max()) * (1.04 + 4.0 / a.unit_size)
    h_px = a.unit_size
    w_px = max(8, 2 * int(math.ceil(h_px * half_width / height)))
    s = base_render(a.samples or 128, w_px, h_px)
    rr.add_strands(pts, rad, alb, rr.hair_material(preset))
    furnace = a.unit_light in ("furnace", "in-fur")
    if a.unit_light == "in-fur":
        add_unit_surroundings(a, preset)
    if furnace:
        world(1.0)
    else:  # the earlier lighting, kept to compare with: a key sun, a sun at the eye, a dim world
        world(0.005)
        sun("key", Vector((0.75, 0.25, 0.6)).normalized(), 0.8)
    views, tmp = [], a.unit_out + ".exr"
    os.makedirs(a.unit_out, exist_ok=True)
    for i, th in enumerate(thetas):
        t = math.radians(th)
        view = (0.0, math.sin(t), math.cos(t))  # phi = 90: v = sin(theta) s + cos(theta) t
        up = np.array([0.0, -math.cos(t), math.sin(t)])
        cam, _, _ = ortho_camera(view, up, tuple(up * mids[i]), height, w_px / h_px)
        eye_light = None if furnace else sun("eye", view, 0.45)
        s.render.filepath = tmp
        bpy.ops.render.render(write_still=True)
        if eye_light:
            bpy.data.objects.remove(eye_light)
        bpy.data.objects.remove(cam)
        px = read_exr(tmp)
        alpha = np.clip(px[..., 3], 0, 1)
        lum = px[..., 0] * 0.2126 + px[..., 1] * 0.7152 + px[..., 2] * 0.0722  # premultiplied
        gray = np.where(alpha > 1e-4, lum / np.maximum(alpha, 1e-4), 0.0)
        views.append({"theta": th, "gray": gray, "alpha": alpha,
                      "root": [0.5, min(1.0, max(0.0, 0.5 - mids[i] / height))]})
    os.remove(tmp)
    num = sum(float((v["gray"] * v["alpha"]).sum()) for v in views)
    den = sum(float(v["alpha"].sum()) for v in views)
    k = 0.6 * den / max(num, 1e-9)
    entries = []
    for i, v in enumerate(views):
        name = "view%02d_t%03d.png" % (i, round(v["theta"]))
        g = np.round(srgb_encode(v["gray"] * k) * 255).astype(np.uint8)
        al = np.round(v["alpha"] * 255).astype(np.uint8)
        write_png(os.path.join(a.unit_out, name), np.stack([g, al], -1))
        entries.append({"aspect": round(w_px / h_px, 4), "image": name,
                        "root": [0.5, round(v["root"][1], 4)], "theta_deg": v["theta"]})
    unit = {"description": "Cycles acquisition of %s (tools/reference/acquire.py --material %s --seed %d "
            "--unit-light %s)" % (preset, preset, a.seed, a.unit_light),
            "kind": "isotropic", "name": preset, "version": 1, "views": entries}
    with open(os.path.join(a.unit_out, "unit.json"), "w") as f:
        json.dump(unit, f, indent=2)
        f.write("\n")


# ---- the BTF ----

def ubo_directions():
    d = []
    for th, n in ((0, 1), (15, 6), (30, 12), (45, 18), (60, 20), (75, 24)):
        d += [(th, 360.0 * i / n) for i in range(n)]
    return d


def direction(th, ph):
    t, p = math.radians(th), math.radians(ph)
    return (math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t))


def tilt_frame(elevation_deg):
    """The tuft frame's axes (r, s, t) in the patch frame (z up, tilt towards +x): t the tilt
    direction at `elevation_deg` above the plane, r the normal side, s across."""
    e = math.radians(elevation_deg)
    return (np.array([-math.sin(e), 0.0, math.cos(e)]), np.array([0.0, -1.0, 0.0]),
            np.array([math.cos(e), 0.0, math.sin(e)]))


def place_tufts(preset, rng, pts, rad, x0, y0, jitter, elevation_deg):
    """Tufts of grooms.TUFTS (pts [T, ...] in their tilt frame) planted at (x0, y0) in the patch
    frame, each moved by up to +-jitter/2, turned about the normal (within 12 degrees for fur, any
    angle otherwise) and scaled as grooms.build_groom does; strands end at the base plane.
    Returns (points [T * strands, n, 3], radii)."""
    T = len(x0)
    x0 = x0 + jitter * (rng.random(T) - 0.5)
    y0 = y0 + jitter * (rng.random(T) - 0.5)
    turn = np.radians(12.0) * (2 * rng.random(T) - 1) if preset == "fur" else 2 * math.pi * rng.random(T)
    scale = 0.92 + 0.16 * rng.random(T)  # as grooms.build_groom
    r, s, t = tilt_frame(elevation_deg)
    q = (pts[..., 0:1] * r + pts[..., 1:2] * s + pts[..., 2:3] * t) * scale[:, None, None, None]
    ct, st = np.cos(turn)[:, None, None], np.sin(turn)[:, None, None]
    xr, yr = ct * q[..., 0] - st * q[..., 1], st * q[..., 0] + ct * q[..., 1]
    world_pts = np.stack([xr + x0[:, None, None], yr + y0[:, None, None], np.maximum(q[..., 2], 0.0)], -1)
    return world_pts.reshape(-1, pts.shape[2], 3), (rad * scale[:, None, None]).reshape(-1, pts.shape[2])


def patch_strands(preset, seed, copies, density, elevation_deg):
    """A square patch in the patch frame (z up, tilt towards +x) in strand units (a strand is
    about 1 long), one period = TUFTS_A_SIDE / density wide, with its copies within `copies`
    periods around it. Returns (points, radii, albedos, period)."""
    rng = np.random.default_rng(seed)
    n = TUFTS_A_SIDE
    period = n / density
    pts, rad, alb = grooms.TUFTS[preset](rng, n * n)
    jj, ii = np.divmod(np.arange(n * n), n)
    world_pts, rad = place_tufts(preset, rng, pts, rad, period * (ii + 0.5) / n, period * (jj + 0.5) / n,
                                 0.7 * period / n, elevation_deg)
    alb = alb.reshape(-1, 3)
    all_p, all_r, all_a = [], [], []
    for dj in range(-copies, copies + 1):
        for di in range(-copies, copies + 1):
            all_p.append(world_pts + np.array([di * period, dj * period, 0.0]))
            all_r.append(rad)
            all_a.append(alb)
    return np.concatenate(all_p), np.concatenate(all_r), np.concatenate(all_a), period


def light_directions():
    """The UBO2003 directions, rings of 24 at 85 and 90 degrees (grazing), and rings of 24 at
    100 and 110 degrees: below the patch's horizon, where a volume of fur over a curved body
    still catches light (the base plane casts no shadow, so such a light reaches the fibres
    through the fur beside them, and the base itself, lit from behind, stays dark)."""
    ring = lambda th: [(th, 360.0 * i / 24) for i in range(24)]
    return ubo_directions() + ring(85) + ring(90) + ring(100) + ring(110)


def write_exr(path, rgb):
    """rgb: [H, W, 3] linear float, top row first; written as a float RGB OpenEXR."""
    h, w, _ = rgb.shape
    img = bpy.data.images.new("out", w, h, alpha=False, float_buffer=True)
    # Non-Color: saved as given. A new float image is otherwise taken as linear and written
    # through the display transform (sRGB-encoded numbers in a file every reader takes as linear).
    img.colorspace_settings.name = "Non-Color"
    px = np.ones((h, w, 4), dtype=np.float32)
    px[..., :3] = rgb[::-1]
    img.pixels.foreach_set(px.reshape(-1))
    img.filepath_raw = path + ".tmp.exr"
    img.file_format = "OPEN_EXR"
    img.save()
    bpy.data.images.remove(img)
    os.replace(path + ".tmp.exr", path)


def rectify(img, px_x, px_y, res):
    x0, y0 = np.clip(np.floor(px_x).astype(int), 0, res - 2), np.clip(np.floor(px_y).astype(int), 0, res - 2)
    fx, fy = np.clip(px_x - x0, 0, 1)[..., None], np.clip(px_y - y0, 0, 1)[..., None]
    return (img[y0, x0] * (1 - fx) * (1 - fy) + img[y0, x0 + 1] * fx * (1 - fy) +
            img[y0 + 1, x0] * (1 - fx) * fy + img[y0 + 1, x0 + 1] * fx * fy)


def setup_patch(a, res, lights):
    """The patch scene: strands, base, a sun in its own light group per direction of `lights`, the
    compositor writing each group's pass. Returns (scene, light names, pass folder, period in
    Blender units)."""
    preset = a.material
    density = a.density or DENSITY[preset]
    elevation = a.elevation if a.elevation >= 0 else ELEVATION[preset]
    copies = 3
    s = base_render(a.samples or 48, res, res)
    s.render.film_transparent = False
    s.render.use_persistent_data = True  # the BVH is built once for all views
    # No clamping: with a light group per direction Cycles picks one of ~180 suns per light
    # sample and weights it by their count, so the references' indirect clamp (10, right for one
    # sun) cuts most multiply-scattered light. A fur patch at the fur plane's view and light
    # (rectified mean, linear RGB): one sun 0.182 0.159 0.131; 154 suns clamped 0.070 0.061 0.051,
    # unclamped 0.171 0.140 0.105.
    s.cycles.sample_clamp_indirect = 0.0
    pts, rad, alb, period = patch_strands(preset, a.seed, copies, density, elevation)
    L = a.strand_length
    # The strands of tufts far from the period cannot be seen through it; they still shade it.
    rr.add_strands(pts * L, rad * L, alb, rr.hair_material(preset))
    ground = bpy.data.meshes.new("ground")
    big = (copies + 1.0) * period * L
    ground.from_pydata([(-big, -big, 0), (big, -big, 0), (big, big, 0), (-big, big, 0)], [], [(0, 1, 2, 3)])
    gobj = bpy.data.objects.new("ground", ground)
    gobj.visible_shadow = False
    ground.materials.append(rr.diffuse_material("base", tuple(0.5 * np.asarray(grooms.BASE_ALBEDO[preset]))))
    s.collection.objects.link(gobj)
    w = bpy.data.worlds.new("black")
    w.use_nodes = True
    w.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    s.world = w
    vl = s.view_layers[0]
    names = []
    for k, (th, ph) in enumerate(lights):
        name = "L%03d" % k
        vl.lightgroups.add(name=name)
        sun(name, direction(th, ph), 1.0, group=name)
        names.append(name)
    s.use_nodes = True
    nt = s.node_tree
    nt.nodes.clear()
    rl = nt.nodes.new("CompositorNodeRLayers")
    fo = nt.nodes.new("CompositorNodeOutputFile")
    tmp = os.path.join(a.btf_out, ".passes")
    os.makedirs(tmp, exist_ok=True)
    fo.base_path = tmp
    fo.format.file_format = "OPEN_EXR"
    fo.format.color_depth = "32"
    fo.file_slots.clear()
    for name in names:
        fo.file_slots.new(name)
        nt.links.new(rl.outputs["Combined_" + name], fo.inputs[name])
    s.render.filepath = os.path.join(tmp, "combined.exr")
    return s, names, tmp, period * L


def write_sample(a, light, view, c):
    out = os.path.join(a.btf_out, "tl%03d pl%03d tv%03d pv%03d.%s" % (
        round(light[0]), round(light[1]), round(view[0]), round(view[1]), a.format))
    if a.format == "exr":
        write_exr(out, np.ascontiguousarray(c, dtype=np.float32))
    else:
        write_png(out, np.round(srgb_encode(c) * 255).astype(np.uint8))


def acquire_btf(a):
    views = ubo_directions()
    lights = light_directions()
    N = a.btf_size
    res = 2 * N  # the period's projection at about N pixels across, plus the margin
    os.makedirs(a.btf_out, exist_ok=True)
    s, names, tmp, P = setup_patch(a, res, lights)
    # The patch's description is mirror-symmetric about its xz plane (the tilt leans towards +x,
    # the tufts' turns and jitter are symmetric), so the view (theta, phi) under the light
    # (theta_l, phi_l) is the view (theta, 360 - phi) under (theta_l, 360 - phi_l) with the
    # rectified image's rows flipped (base y -> period - y). Only the views with phi in [0, 180]
    # are rendered; the others are written as those mirrors (46 renders instead of 81).
    rendered = [d for d in views if d[1] <= 180.0 + 1e-6]
    mirrors = {d: [m for m in views if m[1] > 180.0 + 1e-6 and abs(m[0] - d[0]) < 1e-6 and
                   abs((360.0 - m[1]) - d[1]) < 1e-3] for d in rendered}
    light_index = {(round(th, 3), round(ph % 360.0, 3)): k for k, (th, ph) in enumerate(lights)}
    if a.views:
        rendered = rendered[:a.views]
    timing = []
    for vi, (tv, pv) in enumerate(rendered):
        t0 = time.time()
        v = Vector(direction(tv, pv))
        up_hint = Vector((0, 1, 0)) if abs(v.y) < 0.9 else Vector((1, 0, 0))
        if tv == 0:
            up_hint = Vector((0, 1, 0))
        # Ortho window: the period's base square projected, plus one pixel.
        up = (up_hint - up_hint.dot(v) * v).normalized()
        right = up.cross(v)
        corners = [Vector((x, y, 0)) for x in (0, P) for y in (0, P)]
        xs = [c.dot(right) for c in corners]
        ys = [c.dot(up) for c in corners]
        extent = max(max(xs) - min(xs), max(ys) - min(ys)) * (1 + 2.0 / res)
        center = Vector((0.5 * P, 0.5 * P, 0.0))
        cam, right, up = ortho_camera(tuple(v), tuple(up), tuple(center), extent, 1.0)
        s.frame_set(1)
        bpy.ops.render.render(write_still=False)
        bpy.data.objects.remove(cam)
        # Rectify: base point (x, y, 0) -> image position.
        jj, ii = np.mgrid[0:N, 0:N]
        bx, by = P * (ii + 0.5) / N, P * (1.0 - (jj + 0.5) / N)
        rel = np.stack([bx - 0.5 * P, by - 0.5 * P, np.zeros_like(bx)], -1)
        u = (rel @ np.array(right)) / extent + 0.5  # 0..1 left to right
        w_ = 0.5 - (rel @ np.array(up)) / extent  # 0..1 top to bottom
        px_x, px_y = u * res - 0.5, w_ * res - 0.5
        for k, name in enumerate(names):
            path = os.path.join(tmp, "%s%04d.exr" % (name, 1))
            c = rectify(read_exr(path)[..., :3], px_x, px_y, res)
            os.remove(path)
            tl, pl = lights[k]
            write_sample(a, (tl, pl), (tv, pv), c)
            for mv in mirrors[(tv, pv)]:
                ml = lights[light_index[(round(tl, 3), round((360.0 - pl) % 360.0, 3))]]
                write_sample(a, ml, mv, c[::-1])
        timing.append(time.time() - t0)
        print("acquire: view %d/%d (theta %g, phi %g): %.1f s" % (vi + 1, len(rendered), tv, pv, timing[-1]),
              flush=True)
    for f in os.listdir(tmp):
        os.remove(os.path.join(tmp, f))
    os.rmdir(tmp)
    return timing


def main():
    a = parse_args()
    if not a.unit_out and not a.btf_out:
        sys.exit("acquire.py: nothing to do (give --unit-out and/or --btf-out)")
    t0 = time.time()
    if a.unit_out:
        acquire_unit(a)
    t1 = time.time()
    if a.btf_out:
        acquire_btf(a)
    t2 = time.time()
    print("acquire: unit %.1f s, BTF %.1f s" % (t1 - t0, t2 - t1))


if __name__ == "__main__":
    main()
