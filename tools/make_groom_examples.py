#!/usr/bin/env python3
"""Writes the small inputs of the groom and map examples (examples/grooms/), deterministically:

  density.png, length.png, tilt.png, color.png  64x64 maps for Spot's UV chart (maps.*):
      density  1 with three bald stripes across u (0), length 0.5..1 growing with v,
      tilt     tangent-space RGB: leaning along +u, raised about 35 degrees,
      color    brown and cream bands (a tabby's stripes);
  sphere_groom.tfx  a TressFX 3.0 groom for data/meshes/sphere.obj (unit radius): 3,000 strands of
      4 points, roots on the unit sphere (golden-spiral spacing), combed down toward -y and raised
      30 degrees, longer at the equator (0.08..0.2), each strand bending down along its length.

Standard library only: python3 tools/make_groom_examples.py [OUT_DIR] (default examples/grooms).
"""
import math
import os
import struct
import sys
import zlib


def write_png(path, width, height, rows, channels):
    """8-bit gray (1) or RGB (3) PNG from rows of ints 0..255."""
    kind = {1: 0, 3: 2}[channels]
    raw = b"".join(b"\x00" + bytes(r) for r in rows)

    def chunk(tag, data):
        c = struct.pack(">I", len(data)) + tag + data
        return c + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, kind, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def maps(out, n=64):
    # Row 0 is the top of the image: v = 1 - (y + 0.5) / n.
    uv = [[((x + 0.5) / n, 1 - (y + 0.5) / n) for x in range(n)] for y in range(n)]
    bald = lambda u: any(abs(u - c) < 0.03 for c in (0.2, 0.5, 0.8))
    write_png(os.path.join(out, "density.png"), n, n, [[0 if bald(u) else 255 for u, _ in r] for r in uv], 1)
    write_png(os.path.join(out, "length.png"), n, n, [[round(255 * (0.5 + 0.5 * v)) for _, v in r] for r in uv], 1)
    e = math.radians(35)
    t = (0.5 + 0.5 * math.cos(e), 0.5, 0.5 + 0.5 * math.sin(e))
    write_png(os.path.join(out, "tilt.png"), n, n, [[c for _ in r for c in (round(255 * x) for x in t)] for r in uv], 3)
    brown, cream = (120, 72, 40), (235, 215, 180)
    stripe = lambda u, v: brown if math.sin(2 * math.pi * (6 * u + 0.5 * math.sin(2 * math.pi * v))) > 0.2 else cream
    write_png(os.path.join(out, "color.png"), n, n, [[c for u, v in r for c in stripe(u, v)] for r in uv], 3)


def normalize(v):
    l = math.sqrt(sum(c * c for c in v))
    return tuple(c / l for c in v)


def groom(out, strands=3000, per=4):
    pts = []
    for i in range(strands):
        y = 1 - 2 * (i + 0.5) / strands
        r, phi = math.sqrt(max(0.0, 1 - y * y)), i * math.pi * (3 - math.sqrt(5))
        n = (r * math.cos(phi), y, r * math.sin(phi))
        down = (0, -1, 0)
        d = sum(a * b for a, b in zip(down, n))
        a = tuple(dc - d * nc for dc, nc in zip(down, n))
        a = normalize(a) if sum(c * c for c in a) > 1e-8 else normalize((n[1], -n[0], 0) if abs(n[2]) > 0.9 else (1, 0, 0))
        length = 0.08 + 0.12 * r
        p = n
        for k in range(per):
            pts.append(p)
            e = math.radians(30 - 15 * k)  # bends down along the strand
            step = tuple(math.cos(e) * ac + math.sin(e) * nc for ac, nc in zip(a, n))
            p = tuple(pc + length / (per - 1) * sc for pc, sc in zip(p, step))
    header = bytearray(148)
    struct.pack_into("<fII", header, 0, 3.0, strands, per)
    struct.pack_into("<I", header, 144, 148)
    with open(os.path.join(out, "sphere_groom.tfx"), "wb") as f:
        f.write(bytes(header) + b"".join(struct.pack("<3f", *p) for p in pts))


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "examples", "grooms")
    os.makedirs(out, exist_ok=True)
    maps(out)
    groom(out)
