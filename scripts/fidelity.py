#!/usr/bin/env python3
"""Measures pelt against the committed Cycles references (data/references/) with `pelt compare`.

    python3 scripts/fidelity.py [--pelt build/pelt] [--write] [NAME...]

For every reference scene NAME (tools/reference/scenes/NAME.json with data/references/NAME.png):
renders pelt's picture of that scene in each variant (CPU per pixel — the scene as written —,
CPU per image, and the GL backend when the binary has it), compares each with the reference
(the bare body NAME_bare.png gives the silhouette band), renders the scene's second groom (its
seeds + 100, as make_references.py made NAME_seed2.png) and compares it with Cycles' second groom,
and compares the second Cycles groom with the first: the ceiling. Where a reference has its twin (NAME_noise.png,
NAME_seed2_noise.png: the same groom path-traced again with another noise seed), the comparisons
pass it to `pelt compare --twin`, which takes the path tracer's noise out of the reference's strand
contrast and gradient statistics. Prints a Markdown table per scene.

--write also stores the numbers the fidelity regression test (tests/fidelity) holds pelt to, in
tests/fidelity/baseline.tsv, and the tables in docs/fidelity.md between its "fidelity-table"
markers. Run it after a change that makes the pictures closer, and commit both.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = os.path.join(ROOT, "tools", "reference", "scenes")
REFS = os.path.join(ROOT, "data", "references")
sys.path.insert(0, os.path.join(ROOT, "tools", "reference"))
import make_references  # noqa: E402  (the second groom's seeds, as the references were made)

# name, extra `pelt render` arguments. The test (tests/fidelity/fidelity_test.cpp) uses the same.
VARIANTS = [
    ("cpu_per_pixel", []),
    ("cpu_per_image", ["--set", "composite=per_image", "--set", "btf.offset=0"]),
    ("gl_per_pixel", ["--backend", "gl"]),
]
# The metrics the regression test holds, and the table's columns.
METRICS = ["coverage_iou", "band_iou", "ssim", "ssim_lowpass", "ssim_coarse", "mean_luminance_ratio",
           "strand_contrast_ratio", "local_coherence_diff", "luminance_w1", "dark_outliers_fraction"]


# The scores issue 19 asks to be alike on two grooms (the similarity measures and the energy); the
# strand measures differ between the two Cycles grooms themselves by a few per cent (the ceiling).
SCORES = ["coverage_iou", "band_iou", "ssim", "ssim_lowpass", "ssim_coarse", "mean_luminance_ratio"]


def spread(m1, m2):
    return max(abs(m2[k] - m1[k]) for k in SCORES if m2[k] is not None and m1[k] is not None)


def groom2_sets(scene_path):
    with open(scene_path) as f:
        return make_references.groom2_sets(json.load(f))


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if r.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(cmd), r.returncode, r.stderr.strip()))
    return r.stdout


def twin_of(png):
    """The reference's twin: the same groom path-traced again with another noise seed."""
    t = png[:-4] + "_noise.png"
    return t if os.path.exists(t) else None


def compare(pelt, a, b, body, twin=None, twin_a=None):
    cmd = [pelt, "compare", a, b, "--body", body, "--json", "-q"]
    if twin:
        cmd += ["--twin", twin]
    if twin_a:
        cmd += ["--twin-a", twin_a]
    return json.loads(run(cmd))


def has_gl(pelt):
    return "OpenGL backend" in run([pelt, "--version"])


def scene_names(names):
    if names:
        return names
    out = []
    for f in sorted(os.listdir(SCENES)):
        n = f[:-5]
        if f.endswith(".json") and not n.endswith("_bare") and os.path.exists(os.path.join(REFS, n + ".png")):
            out.append(n)
    return out


def cycles_seconds(name):
    try:
        with open(os.path.join(REFS, name + ".json")) as f:
            t = json.load(f)
        return t.get("setup_s", 0) + t.get("render_s", 0), t.get("setup_cpu_s", 0) + t.get("render_cpu_s", 0)
    except (OSError, ValueError):
        return None, None


def fmt(v):
    if v is None:
        return "–"
    if isinstance(v, float):
        return "%.3f" % v
    return str(v)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--pelt", default=os.path.join(ROOT, "build", "pelt"))
    ap.add_argument("--write", action="store_true")
    a = ap.parse_args()
    gl = has_gl(a.pelt)
    tables, baseline = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name in scene_names(a.names):
            ref = os.path.join(REFS, name + ".png")
            body = os.path.join(REFS, name + "_bare.png")
            scene = os.path.join(SCENES, name + ".json")
            rows = []
            for variant, extra in VARIANTS:
                if variant.startswith("gl") and not gl:
                    continue
                out = os.path.join(tmp, "%s_%s.png" % (name, variant))
                t0 = time.time()
                run([a.pelt, "render", scene, "-q", "-o", out] + extra)
                wall = time.time() - t0
                m = compare(a.pelt, out, ref, body, twin_of(ref))
                rows.append((variant, m, "%.2f s" % wall))
                for k in METRICS:
                    baseline.append("%s\t%s\t%s\t%.6f" % (name, variant, k, m[k]))
                if variant == "cpu_per_pixel":
                    first, first_out = m, out
            seed2 = os.path.join(REFS, name + "_seed2.png")
            if os.path.exists(seed2):
                # pelt's picture of the second groom (the same description, its seeds: the
                # settings make_references.py made it with) against Cycles' picture of it: a
                # renderer faithful to the description, not fitted to one picture, scores alike on
                # both grooms (issue 19: within 0.02; the fidelity test holds SCORES to that).
                out2 = os.path.join(tmp, "%s_groom2.png" % name)
                run([a.pelt, "render", scene, "-q", "-o", out2] + groom2_sets(scene))
                m2 = compare(a.pelt, out2, seed2, body, twin_of(seed2))
                rows.append(("groom 2: pelt vs Cycles", m2, "largest score difference %.3f" % spread(first, m2)))
                # The first groom's picture against the second groom's: how much the scores owe to
                # pelt drawing its strands where the first groom has them (fine SSIM, mostly).
                m12 = compare(a.pelt, first_out, seed2, body, twin_of(seed2))
                rows.append(("cpu_per_pixel vs Cycles groom 2", m12, "largest score difference %.3f" % spread(first, m12)))
                wall, cpu = cycles_seconds(name)
                rows.append(("ceiling (Cycles seed 2)", compare(a.pelt, seed2, ref, body, twin_of(ref), twin_of(seed2)),
                             "Cycles %.0f s (%.0f s CPU)" % (wall, cpu) if wall else ""))
            head = "| %s | " % name + " | ".join(METRICS) + " | time (process) |"
            lines = ["#### " + name, "", head, "|" + "---|" * (len(METRICS) + 2)]
            for label, m, t in rows:
                lines.append("| %s | " % label + " | ".join(fmt(m[k]) for k in METRICS) + " | %s |" % t)
            tables.append("\n".join(lines))
    text = "\n\n".join(tables)
    print(text)
    if a.write:
        with open(os.path.join(ROOT, "tests", "fidelity", "baseline.tsv"), "w") as f:
            f.write("# made by scripts/fidelity.py --write: SCENE\tVARIANT\tMETRIC\tVALUE\n")
            f.write("\n".join(baseline) + "\n")
        doc = os.path.join(ROOT, "docs", "fidelity.md")
        with open(doc) as f:
            d = f.read()
        begin, end = "<!-- fidelity-table begin -->", "<!-- fidelity-table end -->"
        if begin not in d or end not in d:
            sys.exit("fidelity: docs/fidelity.md has no fidelity-table markers")
        d = d[:d.index(begin) + len(begin)] + "\n\n" + text + "\n\n" + d[d.index(end):]
        with open(doc, "w") as f:
            f.write(d)


if __name__ == "__main__":
    main()
