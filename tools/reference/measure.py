#!/usr/bin/python3
"""Quick measurements of two RGBA PNGs (a pelt render and its reference), with numpy only.

    python3 tools/reference/measure.py A.png B.png [--json]

Prints the IoU of their coverage (alpha >= 0.5), and each one's mean luminance: Rec. 709 of
the linear (sRGB-decoded) colour, averaged over its covered pixels with alpha as the weight, and
the ratio A / B. `pelt compare` measures much more; this checks alignment and exposure.
"""

import json
import struct
import sys
import zlib

import numpy as np


def read_png(path):
    """[H, W, 4] float in 0..1 (RGBA; gray and gray+alpha widened), 8-bit non-interlaced PNGs."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit("%s: not a PNG" % path)
    pos, idat, hdr = 8, b"", None
    while pos < len(data):
        n, tag = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if tag == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif tag == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = hdr
    if depth != 8 or interlace:
        raise SystemExit("%s: only 8-bit non-interlaced PNGs are read here" % path)
    ch = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, 1 + w * ch)
    out = np.zeros((h, w * ch), dtype=np.int32)
    prev = np.zeros(w * ch, dtype=np.int32)
    for j in range(h):
        ft, line = raw[j, 0], raw[j, 1:].astype(np.int32)
        if ft == 0:
            cur = line
        elif ft == 2:
            cur = (line + prev) & 255
        else:
            cur = np.zeros_like(line)
            for i in range(w * ch):
                a = cur[i - ch] if i >= ch else 0
                b = prev[i]
                c = prev[i - ch] if i >= ch else 0
                if ft == 1:
                    p = a
                elif ft == 3:
                    p = (a + b) >> 1
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[i] = (line[i] + p) & 255
        out[j] = cur
        prev = cur
    img = out.reshape(h, w, ch).astype(np.float64) / 255.0
    if ch == 1:
        img = np.concatenate([img.repeat(3, 2), np.ones((h, w, 1))], 2)
    elif ch == 2:
        img = np.concatenate([img[..., :1].repeat(3, 2), img[..., 1:]], 2)
    elif ch == 3:
        img = np.concatenate([img, np.ones((h, w, 1))], 2)
    return img


def linear(c):
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def mean_luminance(img):
    lum = linear(img[..., :3]) @ np.array([0.2126, 0.7152, 0.0722])
    a = img[..., 3]
    return float((lum * a).sum() / max(a.sum(), 1e-9))


def main():
    args = [x for x in sys.argv[1:] if not x.startswith("--")]
    if len(args) != 2:
        raise SystemExit(__doc__)
    a, b = read_png(args[0]), read_png(args[1])
    if a.shape != b.shape:
        raise SystemExit("the images differ in size: %s vs %s" % (a.shape, b.shape))
    ma, mb = a[..., 3] >= 0.5, b[..., 3] >= 0.5
    iou = float((ma & mb).sum() / max((ma | mb).sum(), 1))
    la, lb = mean_luminance(a), mean_luminance(b)
    res = {"coverage_iou": round(iou, 4), "mean_luminance_a": round(la, 4), "mean_luminance_b": round(lb, 4),
           "luminance_ratio": round(la / lb, 4) if lb > 0 else None,
           "coverage_a": round(float(ma.mean()), 4), "coverage_b": round(float(mb.mean()), 4)}
    if "--json" in sys.argv:
        print(json.dumps(res))
    else:
        for k, v in res.items():
            print("%-18s %s" % (k, v))


if __name__ == "__main__":
    main()
