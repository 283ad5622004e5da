#!/usr/bin/env python3
"""Writes data/environments/sky_glow.hdr: a small procedural equirectangular sky (128 x 64,
Radiance RGBE, run-length encoded) for examples/bunny_fur_sky.json. Nothing downloaded.

    python3 tools/make_sky_hdr.py [OUT.hdr]

The sky, in pelt's equirectangular mapping (docs/scene.md: u = 0.5 + atan2(d.R, -d.F) / 2 pi,
v = acos(d.up) / pi; for up +y, F = +z, R = +x): a blue zenith fading to a pale horizon, a
warm glow around a low sun at azimuth SUN_AZ_DEG (counter-clockwise from +z seen from above, as
camera.azimuth_deg) and elevation SUN_EL_DEG, and a dim brown ground. The sun's disc itself is
left out: a sun belongs in a directional light (the scene has one along the same direction).
"""

import math
import os
import sys

W, H = 128, 64
SUN_AZ_DEG, SUN_EL_DEG = 40.0, 25.0


def radiance(d, sun):
    t = d[1]  # elevation sine, up = +y
    if t < 0:
        g = 0.05 + 0.03 * math.exp(8 * t)  # ground, a little brighter near the horizon
        return (g * 1.0, g * 0.85, g * 0.65)
    zen, hor = (0.10, 0.16, 0.34), (0.42, 0.45, 0.50)
    k = math.sqrt(t)
    sky = [h + (z - h) * k for z, h in zip(zen, hor)]
    c = max(-1.0, min(1.0, sum(a * b for a, b in zip(d, sun))))
    glow = 0.9 * math.exp(-(1 - c) * 18) + 0.15 * math.exp(-(1 - c) * 3)
    return tuple(s + glow * w for s, w in zip(sky, (1.0, 0.75, 0.45)))


def direction(u, v):
    psi, theta = (u - 0.5) * 2 * math.pi, v * math.pi
    s = math.sin(theta)
    # d = cos(theta) up + sin(theta) (sin(psi) R - cos(psi) F), up = +y, R = +x, F = +z
    return (s * math.sin(psi), math.cos(theta), -s * math.cos(psi))


def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return (0, 0, 0, 0)
    f, e = math.frexp(m)
    s = 256.0 / 2.0 ** e
    return (min(255, int(r * s)), min(255, int(g * s)), min(255, int(b * s)), e + 128)


def rle(channel):
    out, x, n = bytearray(), 0, len(channel)
    while x < n:
        run = 1
        while x + run < n and run < 127 and channel[x + run] == channel[x]:
            run += 1
        if run >= 3:
            out += bytes([128 + run, channel[x]])
            x += run
            continue
        lit = 0
        while x + lit < n and lit < 128:
            r2 = 1
            while x + lit + r2 < n and r2 < 3 and channel[x + lit + r2] == channel[x + lit]:
                r2 += 1
            if r2 >= 3:
                break
            lit += 1
        out += bytes([lit]) + bytes(channel[x:x + lit])
        x += lit
    return out


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "data", "environments", "sky_glow.hdr")
    a, e = math.radians(SUN_AZ_DEG), math.radians(SUN_EL_DEG)
    sun = (math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a))
    data = bytearray(b"#?RADIANCE\n# procedural sky with a sun glow, tools/make_sky_hdr.py\n"
                     b"FORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (H, W))
    for y in range(H):
        px = [rgbe(*radiance(direction((x + 0.5) / W, (y + 0.5) / H), sun)) for x in range(W)]
        data += bytes([2, 2, W >> 8, W & 255])
        for c in range(4):
            data += rle([p[c] for p in px])
    with open(out, "wb") as f:
        f.write(bytes(data))
    print("wrote", out, len(data), "bytes")


if __name__ == "__main__":
    main()
