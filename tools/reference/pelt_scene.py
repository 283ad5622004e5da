"""Reading a pelt scene the way pelt does, for the reference renders (no Blender needed here).

What is read: the mesh (OBJ, OFF, ASCII PLY; positions and triangles, no transforms, so its
bounds are pelt's), the keys of docs/scene.md with pelt's defaults, and the camera of
src/raster/camera.cpp (make_camera): fitted distance and orthographic height, grown by the
margin pelt passes (micropolygons.size times the model's length).
"""

import json
import math
import os

DEFAULTS = {
    "sampling": {"count": 10230, "method": "blue_noise", "seed": 1},
    "tilt": {"mode": "normal", "direction": [0, 0, -1], "elevation_deg": 30, "jitter_deg": 0, "seed": 2},
    "micropolygons": {"size": 0.04, "aspect": 0, "anchor": "center"},
    "lights": [{"type": "directional", "direction": [0.3, 0.6, 0.75], "color": [1, 1, 1]}],
    "camera": {"projection": "perspective", "up": [0, 1, 0], "fov_deg": 30, "ortho_height": 0,
               "azimuth_deg": 0, "elevation_deg": 10, "distance": 0},
    "image": {"width": 512, "height": 512},
}


def _sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def _add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def _mul(a, k):
    return [a[0] * k, a[1] * k, a[2] * k]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _norm(a):
    n = math.sqrt(_dot(a, a))
    return _mul(a, 1.0 / n) if n > 0 else list(a)


def load_scene(path):
    """The scene as a dict with pelt's defaults filled in; paths made absolute."""
    with open(path) as f:
        scene = json.load(f)
    base = os.path.dirname(os.path.abspath(path))
    out = {}
    for key, value in DEFAULTS.items():
        if isinstance(value, dict):
            merged = dict(value)
            merged.update(scene.get(key, {}))
            out[key] = merged
        else:
            out[key] = scene.get(key, value)
    mesh = scene["mesh"]
    mesh_path = mesh if isinstance(mesh, str) else mesh["path"]
    out["mesh_path"] = os.path.normpath(os.path.join(base, mesh_path))
    unit = scene.get("unit", {})
    out["unit_path"] = os.path.normpath(os.path.join(base, unit["path"])) if "path" in unit else None
    out["raw"] = scene
    out["file"] = os.path.abspath(path)
    return out


def load_mesh(path):
    """(positions, triangles) of an OBJ, OFF or ASCII PLY file; polygons fan-triangulated."""
    ext = os.path.splitext(path)[1].lower()
    pos, tris = [], []
    if ext == ".obj":
        with open(path) as f:
            for line in f:
                parts = line.split()
                if not parts:
                    continue
                if parts[0] == "v":
                    pos.append([float(parts[1]), float(parts[2]), float(parts[3])])
                elif parts[0] == "f":
                    idx = []
                    for p in parts[1:]:
                        i = int(p.split("/")[0])
                        idx.append(i - 1 if i > 0 else len(pos) + i)
                    for k in range(1, len(idx) - 1):
                        tris.append((idx[0], idx[k], idx[k + 1]))
    elif ext == ".off":
        with open(path) as f:
            words = f.read().split()
        assert words[0] == "OFF", path
        nv, nf = int(words[1]), int(words[2])
        w = 4
        for _ in range(nv):
            pos.append([float(words[w]), float(words[w + 1]), float(words[w + 2])])
            w += 3
        for _ in range(nf):
            n = int(words[w])
            idx = [int(x) for x in words[w + 1:w + 1 + n]]
            w += 1 + n
            for k in range(1, n - 1):
                tris.append((idx[0], idx[k], idx[k + 1]))
    else:
        raise SystemExit("tools/reference: %s: only OBJ and OFF meshes are read here" % path)
    return pos, tris


def bounds(pos):
    lo = [min(p[i] for p in pos) for i in range(3)]
    hi = [max(p[i] for p in pos) for i in range(3)]
    return lo, hi


def camera(scene, pos):
    """pelt's make_camera: eye, forward, right, up, projection, fov (radians), ortho height."""
    cd = scene["camera"]
    width, height = scene["image"]["width"], scene["image"]["height"]
    lo, hi = bounds(pos)
    ext = _sub(hi, lo)
    length = max(ext)
    radius = 0.5 * math.sqrt(_dot(ext, ext)) + scene["micropolygons"]["size"] * length
    center = _mul(_add(lo, hi), 0.5)
    target = cd.get("target", center)
    up_hint = cd["up"]
    aspect = width / height
    fov = math.radians(cd["fov_deg"])
    ortho = cd["projection"] == "orthographic"
    if "eye" in cd:
        eye = cd["eye"]
    else:
        ref_fwd = [0, 0, 1] if abs(up_hint[2]) < 0.9 else [1, 0, 0]
        ref_fwd = _norm(_sub(ref_fwd, _mul(up_hint, _dot(ref_fwd, up_hint))))
        ref_right = _cross(up_hint, ref_fwd)
        az, el = math.radians(cd["azimuth_deg"]), math.radians(cd["elevation_deg"])
        d = _add(_mul(_add(_mul(ref_fwd, math.cos(az)), _mul(ref_right, math.sin(az))), math.cos(el)),
                 _mul(up_hint, math.sin(el)))
        dist = cd["distance"]
        if dist <= 0:
            half = 0.5 * fov
            half_narrow = half if aspect >= 1 else math.atan(math.tan(half) * aspect)
            dist = radius * 4.0 if ortho else radius / math.sin(half_narrow)
        eye = _add(target, _mul(d, dist))
    forward = _norm(_sub(target, eye))
    right = _norm(_cross(forward, up_hint))
    up = _cross(right, forward)
    ortho_height = cd["ortho_height"] if cd["ortho_height"] > 0 else 2.0 * radius / min(1.0, aspect)
    return {"eye": eye, "forward": forward, "right": right, "up": up, "orthographic": ortho,
            "fov_y": fov, "ortho_height": ortho_height, "width": width, "height": height,
            "length": length, "radius": radius, "center": center}


def write_scene(path, scene):
    with open(path, "w") as f:
        json.dump(scene, f, indent=2)
        f.write("\n")
