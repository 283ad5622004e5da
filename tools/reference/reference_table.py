#!/usr/bin/env python3
"""Prints the table of committed references for docs/references.md: strands, samples and times
from each timing JSON, and for each bare body pelt's alignment with it (`pelt compare` of pelt's
render of NAME_bare.json against the Cycles bare body: soft coverage IoU, mean-luminance ratio).

    python3 tools/reference/reference_table.py [--pelt build/pelt]
"""
import argparse
import glob
import json
import os
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pelt", default=os.path.join(ROOT, "build", "pelt"))
    a = ap.parse_args()
    print("| reference | strands | samples | set-up (wall / CPU) | render (wall / CPU) "
          "| bare body: coverage IoU, pelt / Cycles | mean-luminance ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for j in sorted(glob.glob(os.path.join(ROOT, "data", "references", "*.json"))):
            n = os.path.basename(j)[:-5]
            with open(j) as f:
                t = json.load(f)
            iou = lum = ""
            if n.endswith("_bare"):
                out = os.path.join(tmp, n + ".png")
                scene = os.path.join(ROOT, "tools", "reference", "scenes", n + ".json")
                subprocess.run([a.pelt, "render", scene, "-q", "-o", out], check=True)
                ref = os.path.join(ROOT, "data", "references", n + ".png")
                r = subprocess.run([a.pelt, "compare", out, ref, "--json", "-q"], capture_output=True, text=True,
                                   check=True)
                m = json.loads(r.stdout)
                iou, lum = "%.4f" % m["coverage_iou"], "%.3f" % m["mean_luminance_ratio"]
            s = t.get("strands")
            print("| `%s.png` | %s | %s | %.0f s / %.0f s | %.0f s / %.0f s | %s | %s |" %
                  (n, "{:,}".format(s) if isinstance(s, int) else "—", t.get("samples"), t.get("setup_s", 0),
                   t.get("setup_cpu_s", 0), t.get("render_s", 0), t.get("render_cpu_s", 0), iou, lum))


if __name__ == "__main__":
    main()
