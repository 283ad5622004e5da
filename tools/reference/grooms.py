"""Explicit strands for the reference renders, from the same description pelt uses.

A groom is one tuft of the material at every sampling point of the scene (the points and tilts
`pelt sample` writes for the scene's sampling and tilt keys), built in that point's tilt frame
(docs/units.md: r = the normal made perpendicular to the tilt t, s = t x r, the tuft growing along
t from a root on the surface) and scaled so that the tuft is as large on the surface as pelt's
micropolygon: the unit's image height (micropolygons.size x the model's length) spans the tuft's
tallest projection over the unit's view angles, the framing `pelt unit synth` uses.

The tufts follow the procedural model of src/material/strands.cpp (the model the bundled units
and BTFs were made from), written again here with numpy and its own random numbers:
  fur    a lock of 48 tapered, curved hairs (12% longer guard hairs) bending to the skin side;
  carpet a cut-pile tuft of two twisted plies of 26 fibres, the cut ends splayed open;
  towel  a terry loop of two twisted plies of 13 fibres, a few loose ones.
Each tuft is turned about its axis by a random angle (within 12 degrees for fur, any for carpet
and towel) and scaled by 0.92-1.08, as make_patch() does.
"""

import math
import struct

import numpy as np

TWO_PI = 2.0 * math.pi

BASE_ALBEDO = {"fur": (0.50, 0.38, 0.27), "carpet": (0.46, 0.15, 0.11), "towel": (0.78, 0.76, 0.70)}


def read_points_ply(path):
    """x y z nx ny nz tx ty tz of a `pelt sample` PLY (binary little-endian or ASCII)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").split("\n")
    count, props, binary = 0, [], True
    for line in header:
        w = line.split()
        if not w:
            continue
        if w[0] == "format":
            binary = w[1] == "binary_little_endian"
        elif w[0] == "element" and w[1] == "vertex":
            count = int(w[2])
        elif w[0] == "property":
            props.append((w[1], w[2]))
    assert all(t == "float" for t, _ in props), props
    names = [n for _, n in props]
    if binary:
        arr = np.frombuffer(data[end:end + 4 * len(names) * count], dtype="<f4").reshape(count, len(names))
    else:
        arr = np.array([float(x) for x in data[end:].split()], dtype=np.float32).reshape(count, len(names))
    col = {n: i for i, n in enumerate(names)}
    get = lambda keys: arr[:, [col[k] for k in keys]].astype(np.float64)
    return get("xyz"), get(("nx", "ny", "nz")), get(("tx", "ty", "tz"))


def _normalize(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(n, 1e-12)


def _rotate(v, axis, angle):
    """Rodrigues' rotation of rows of v about unit rows of axis by angle (arrays broadcast)."""
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    return v * c + np.cross(axis, v) * s + axis * np.sum(axis * v, axis=-1, keepdims=True) * (1.0 - c)


def _disc(rng, n):
    r, a = np.sqrt(rng.random(n)), TWO_PI * rng.random(n)
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)


def _gauss(rng, n):
    return (rng.random(n) + rng.random(n) + rng.random(n) - 1.5) * 2.0


def _smoothstep(a, b, x):
    t = np.clip((x - a) / (b - a), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def fur_tufts(rng, tufts, count=48, spread=0.05, bend_rate=0.45, n=16):
    """(points [tufts, count, n, 3], radius [tufts, count, n], albedo [tufts, count, 3])."""
    m = tufts * count
    guard = rng.random(m) < 0.12
    root = _disc(rng, m) * spread
    length = np.where(guard, 1.0 + 0.15 * rng.random(m), 0.68 + 0.32 * rng.random(m))
    r0 = np.where(guard, 0.0105, 0.0080 * (0.85 + 0.3 * rng.random(m)))
    r1 = 0.0015
    q = _disc(rng, m)
    d = np.concatenate([root / spread * 0.18 + q * 0.10, np.ones((m, 1))], axis=1)
    d = _normalize(d)
    bend = bend_rate * (0.7 + 0.6 * rng.random(m))
    bend_dir = _normalize(np.stack([-np.ones(m), 0.35 * _gauss(rng, m), np.zeros(m)], -1))
    wave_amp, wave_freq, wave_phase = 0.006 * rng.random(m), 2 + 2 * rng.random(m), TWO_PI * rng.random(m)
    base = np.asarray(BASE_ALBEDO["fur"])
    albedo_base = np.where(guard[:, None], base * 0.7, base)
    k = np.exp(0.18 * _gauss(rng, m))
    tint = np.stack([1 + 0.054 * _gauss(rng, m), np.ones(m), 1 + 0.054 * _gauss(rng, m)], -1)
    albedo = np.clip(albedo_base * k[:, None] * tint, 0.01, 0.95)
    p = np.concatenate([root, np.zeros((m, 1))], axis=1)
    ds = length / (n - 1)
    pts, rad = np.zeros((m, n, 3)), np.zeros((m, n))
    y = np.array([0.0, 1.0, 0.0])
    for k_ in range(n):
        t = k_ / (n - 1)
        side = _normalize(np.cross(d, y))
        pts[:, k_] = p + side * (wave_amp * np.sin(wave_phase + TWO_PI * wave_freq * t) * t)[:, None]
        rad[:, k_] = r1 + (r0 - r1) * (1 - _smoothstep(0.35, 1.0, t))
        axis = np.cross(d, bend_dir)
        al = np.linalg.norm(axis, axis=1)
        ok = al > 1e-6
        d[ok] = _normalize(_rotate(d[ok], axis[ok] / al[ok, None], bend[ok] * ds[ok]))
        p = p + d * ds[:, None]
    pts = pts.reshape(tufts, count, n, 3)
    _align_to_z(pts)
    return pts, rad.reshape(tufts, count, n), albedo.reshape(tufts, count, 3)


def carpet_tufts(rng, tufts, per_ply=26, height=1.0, n=22):
    ply_radius, fibre_spread, twist = 0.042, 0.036, 1.1
    pts, rad, alb = np.zeros((tufts, 2 * per_ply, n, 3)), np.zeros((tufts, 2 * per_ply, n)), None
    lean = _disc(rng, tufts) * 0.05
    albs = []
    for ply in range(2):
        phase = math.pi * ply + 0.3 * _gauss(rng, tufts)
        m = tufts * per_ply
        off = _disc(rng, m).reshape(tufts, per_ply, 2)
        rho = fibre_spread * np.linalg.norm(off, axis=-1)
        beta = np.arctan2(off[..., 1], off[..., 0])
        h = height * (0.95 + 0.08 * rng.random((tufts, per_ply)))
        bloom = 0.5 + 0.6 * rng.random((tufts, per_ply))
        k = np.exp(0.10 * _gauss(rng, m))
        tint = np.stack([1 + 0.03 * _gauss(rng, m), np.ones(m), 1 + 0.03 * _gauss(rng, m)], -1)
        albs.append(np.clip(np.asarray(BASE_ALBEDO["carpet"]) * k[:, None] * tint, 0.01, 0.95).reshape(
            tufts, per_ply, 3))
        for k_ in range(n):
            t = k_ / (n - 1)
            psi = phase[:, None] + TWO_PI * twist * t
            b = beta - TWO_PI * 1.4 * t
            x = ply_radius * np.cos(psi) + rho * np.cos(b)
            yy = ply_radius * np.sin(psi) + rho * np.sin(b)
            opn = _smoothstep(0.72, 1.0, t)
            x, yy = x * (1 + bloom * opn * opn), yy * (1 + bloom * opn * opn)
            x, yy = x + lean[:, 0:1] * t, yy + lean[:, 1:2] * t
            sl = slice(ply * per_ply, (ply + 1) * per_ply)
            pts[:, sl, k_] = np.stack([x, yy, h * t], -1)
            rad[:, sl, k_] = 0.0068 - 0.0012 * t
    alb = np.concatenate(albs, axis=1)
    _align_to_z(pts)
    return pts, rad, alb


def towel_tufts(rng, tufts, per_ply=13, height=0.72, half_width=0.15, n=44):
    h = height * (0.92 + 0.16 * rng.random(tufts))
    w, bulge = half_width, 0.08
    oop = 0.05 * _gauss(rng, tufts)
    ply_radius, fibre_spread, twist = 0.022, 0.018, 3.5

    def centre(u):  # u: scalar; returns [tufts, 3]
        a = math.pi * u
        return np.stack([-math.cos(a) * (w + bulge * math.sin(a)) * np.ones(tufts), oop * math.sin(2 * a),
                         h * math.sin(a)], -1)

    pts, rad = np.zeros((tufts, 2 * per_ply, n, 3)), np.full((tufts, 2 * per_ply, n), 0.0055)
    albs = []
    y = np.array([0.0, 1.0, 0.0])
    for ply in range(2):
        phase = math.pi * ply
        m = tufts * per_ply
        off = _disc(rng, m).reshape(tufts, per_ply, 2)
        rho = fibre_spread * np.linalg.norm(off, axis=-1)
        beta = np.arctan2(off[..., 1], off[..., 0])
        stray = rng.random((tufts, per_ply)) < 0.15
        fuzz = np.where(stray, 0.02, 0.004)
        f1, f2 = TWO_PI * rng.random((tufts, per_ply)), TWO_PI * rng.random((tufts, per_ply))
        k1 = 3 + 4 * rng.random((tufts, per_ply))
        k = np.exp(0.06 * _gauss(rng, m))
        tint = np.stack([1 + 0.018 * _gauss(rng, m), np.ones(m), 1 + 0.018 * _gauss(rng, m)], -1)
        albs.append(np.clip(np.asarray(BASE_ALBEDO["towel"]) * k[:, None] * tint, 0.01, 0.95).reshape(
            tufts, per_ply, 3))
        for k_ in range(n):
            u = k_ / (n - 1)
            c = centre(u)
            tan = _normalize(centre(min(1.0, u + 1e-3)) - centre(max(0.0, u - 1e-3)))
            b0 = _normalize(y[None, :] - np.sum(y[None, :] * tan, -1, keepdims=True) * tan)
            n0 = np.cross(b0, tan)
            psi = phase + TWO_PI * twist * u
            bb = beta + TWO_PI * 2.0 * u
            ox = ply_radius * math.cos(psi) + rho * np.cos(bb)
            oy = ply_radius * math.sin(psi) + rho * np.sin(bb)
            ox = ox + fuzz * np.sin(f1 + k1 * TWO_PI * u) * math.sin(math.pi * u)
            oy = oy + fuzz * np.sin(f2 + 0.7 * k1 * TWO_PI * u) * math.sin(math.pi * u)
            p = c[:, None, :] + ox[..., None] * n0[:, None, :] + oy[..., None] * b0[:, None, :]
            p[..., 2] = np.maximum(p[..., 2], 0.0)
            pts[:, ply * per_ply:(ply + 1) * per_ply, k_] = p
    return pts, rad, np.concatenate(albs, axis=1)


def _align_to_z(pts):
    """Turns each tuft about its root so that the root-to-mean-tip line is +z (in place)."""
    tip = _normalize(pts[:, :, -1, :].mean(axis=1))  # [tufts, 3]
    z = np.array([0.0, 0.0, 1.0])
    c = np.cross(tip, z)
    sn = np.linalg.norm(c, axis=1)
    angle = np.arctan2(sn, tip @ z)
    k = c / np.maximum(sn, 1e-12)[:, None]
    shape = pts.shape
    flat = pts.reshape(shape[0], -1, 3)
    kk = np.broadcast_to(k[:, None, :], flat.shape)
    aa = np.broadcast_to(angle[:, None], flat.shape[:2])
    out = _rotate(flat, kk, aa)
    out[sn < 1e-7] = flat[sn < 1e-7]
    pts[...] = out.reshape(shape)


TUFTS = {"fur": fur_tufts, "carpet": carpet_tufts, "towel": towel_tufts}


def preset_of(scene):
    """The material of a scene: from its unit's folder name (fur, fur_aniso, carpet, towel)."""
    name = scene["raw"].get("reference", {}).get("material")
    if name:
        return name
    unit = scene["unit_path"] or ""
    for p in ("carpet", "towel", "fur"):
        if p in unit.replace("\\", "/").split("/")[-1]:
            return p
    return "fur"


def unit_extent(preset, thetas_deg, size_px=128):
    """The tuft's image height in strand units, as `pelt unit synth` frames its views (isotropic,
    phi = 90: up = sin(theta) t - cos(theta) s), margins included."""
    pts, rad, _ = TUFTS[preset](np.random.default_rng(1), 1)
    p = pts.reshape(-1, 3)
    height = 0.0
    for th in thetas_deg:
        th = math.radians(th)
        up = np.array([0.0, -math.cos(th), math.sin(th)])
        y = p @ up
        height = max(height, y.max() - y.min())
    return (height + 2 * rad.max()) * (1.04 + 4.0 / size_px)


def build_groom(preset, roots, normals, tilts, scale, seed):
    """World-space strands: (points [S, n, 3], radius [S, n], albedo [S, 3])."""
    rng = np.random.default_rng(seed)
    T = len(roots)
    pts, rad, alb = TUFTS[preset](rng, T)
    t = _normalize(tilts)
    r = normals - np.sum(normals * t, -1, keepdims=True) * t
    bad = np.linalg.norm(r, axis=1) < 1e-4
    if bad.any():  # t along n (upright carpet): any tangent will do for these
        alt = np.where(np.abs(t[bad, 0:1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
        r[bad] = alt - np.sum(alt * t[bad], -1, keepdims=True) * t[bad]
    r = _normalize(r)
    s = np.cross(t, r)
    turn = (np.radians(12.0) * (2 * rng.random(T) - 1)) if preset == "fur" else TWO_PI * rng.random(T)
    k = scale * (0.92 + 0.16 * rng.random(T))
    ct, st = np.cos(turn), np.sin(turn)
    x, y, z = pts[..., 0], pts[..., 1], pts[..., 2]
    xr = ct[:, None, None] * x - st[:, None, None] * y
    yr = st[:, None, None] * x + ct[:, None, None] * y
    world = (roots[:, None, None, :] + k[:, None, None, None] *
             (xr[..., None] * r[:, None, None, :] + yr[..., None] * s[:, None, None, :] +
              z[..., None] * t[:, None, None, :]))
    n = pts.shape[2]
    return world.reshape(-1, n, 3), (rad * k[:, None, None]).reshape(-1, n), alb.reshape(-1, 3)
