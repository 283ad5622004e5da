#!/usr/bin/python3
"""Regenerates the Cycles references of data/references/ from tools/reference/scenes/*.json.

    python3 tools/reference/make_references.py [--pelt build/pelt] [NAME...]
            [--samples N] [--out data/references] [--kinds groom,seed2,bare,noise,seed2_noise]

For each scene NAME (every scenes/*.json not ending in _bare.json, or those named):
  scenes/NAME_bare.json   the same scene without unit and BTF (pelt's bare Lambertian body);
  NAME.png, NAME.json     the groom of the scene's seeds (sampling.seed, tilt.seed), its timing;
  NAME_seed2.png/.json    a second groom of the same description (sampling.seed + 100,
                          tilt.seed + 100, another strand seed): the two-groom ceiling;
  NAME_bare.png/.json     the bare body;
  NAME_noise.png/.json, NAME_seed2_noise.png/.json
                          the same two grooms again with another Cycles sampling seed: the
                          difference of the pair is the path tracer's own noise, which
                          `pelt compare --twin` takes out of the reference's fine structure.
The sampling points and tilts come from `pelt sample` of the scene, so the strands stand where
pelt's micropolygons stand. Needs Blender (`apt-get install blender python3-numpy`).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
# Samples per pixel (adaptive threshold 0.005, render_reference.py): at 32 samples and 0.02 the
# path tracer's noise was 54-75 % of a reference's high-pass energy and hid most of its strands'
# coherence from `pelt compare` (docs/references.md, "The path tracer's own noise").
SAMPLES = {"fur": 256, "carpet": 256, "towel": 256}
POINTS_PER_STRAND = {"fur": 8, "carpet": 8, "towel": 16}


def bare_scene(scene):
    s = {k: v for k, v in scene.items() if k not in ("unit", "btf", "pattern", "composite")}
    s["description"] = "The bare body of %s: no unit, no BTF (pelt's Lambertian mesh)." % scene.get(
        "description", "")[:60].rstrip()
    return s


def material(scene):
    unit = scene.get("unit", {}).get("path", "")
    for p in ("carpet", "towel", "fur"):
        if p in os.path.basename(unit):
            return p
    return "fur"


def groom2_sets(scene):
    """`pelt sample` / `pelt render` settings of a scene's second groom: both seeds + 100."""
    sseed = scene.get("sampling", {}).get("seed", 1)
    tseed = scene.get("tilt", {}).get("seed", 2)
    return ["--set", "sampling.seed=%d" % (sseed + 100), "--set", "tilt.seed=%d" % (tseed + 100)]


def render(blender, args):
    """render_reference.py in Blender with `args`; a Python error in it is Blender's exit status."""
    subprocess.run([blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                    os.path.join(HERE, "render_reference.py"), "--"] + args, check=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--pelt", default=os.path.join(ROOT, "build", "pelt"))
    ap.add_argument("--blender", default=shutil.which("blender") or "blender")
    ap.add_argument("--out", default=os.path.join(ROOT, "data", "references"))
    ap.add_argument("--samples", type=int, default=0, help="Cycles samples (default: per material)")
    ap.add_argument("--kinds", default="groom,seed2,bare,noise,seed2_noise")
    a = ap.parse_args()
    if not shutil.which(a.blender):
        sys.exit("make_references: blender not found (apt-get install -y --no-install-recommends blender)")
    scenes_dir = os.path.join(HERE, "scenes")
    names = a.names or sorted(f[:-5] for f in os.listdir(scenes_dir)
                              if f.endswith(".json") and not f.endswith("_bare.json"))
    kinds = a.kinds.split(",")
    os.makedirs(a.out, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="pelt_refs_")
    try:
        for name in names:
            path = os.path.join(scenes_dir, name + ".json")
            with open(path) as f:
                scene = json.load(f)
            bare_path = os.path.join(scenes_dir, name + "_bare.json")
            with open(bare_path, "w") as f:
                json.dump(bare_scene(scene), f, indent=2)
                f.write("\n")
            mat = material(scene)
            samples = a.samples or SAMPLES[mat]
            seed2_sets = groom2_sets(scene)
            jobs = []  # (output, pelt sample's settings, strand seed, Cycles' sampling seed)
            if "groom" in kinds:
                jobs.append((name, [], 1, 0))
            if "seed2" in kinds:
                jobs.append((name + "_seed2", seed2_sets, 2, 0))
            if "noise" in kinds:
                jobs.append((name + "_noise", [], 1, 1))
            if "seed2_noise" in kinds:
                jobs.append((name + "_seed2_noise", seed2_sets, 2, 1))
            plies = {}  # one `pelt sample` per groom: a groom and its noise twin share the points
            for out_name, sets, seed, noise_seed in jobs:
                ply = plies.get(tuple(sets))
                if ply is None:
                    ply = plies[tuple(sets)] = os.path.join(tmp, out_name + ".ply")
                    subprocess.run([a.pelt, "sample", path, "-o", ply] + sets, check=True)
                render(a.blender, ["--scene", path, "--points", ply, "--seed", str(seed),
                                   "--samples", str(samples), "--noise-seed", str(noise_seed),
                                   "--points-per-strand", str(POINTS_PER_STRAND[mat]),
                                   "--out", os.path.join(a.out, out_name + ".png"),
                                   "--timing", os.path.join(a.out, out_name + ".json")])
            if "bare" in kinds:
                render(a.blender, ["--scene", bare_path, "--bare", "--samples", "16",
                                   "--out", os.path.join(a.out, name + "_bare.png"),
                                   "--timing", os.path.join(a.out, name + "_bare.json")])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
