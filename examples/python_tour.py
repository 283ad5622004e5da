"""A tour of pelt's Python module, in notebook-style cells (`# %%`: Jupyter, VS Code and Spyder run
them one at a time; `python3 examples/python_tour.py` runs them all).

Needs the module on the path: from a build, PYTHONPATH=build/python; from an install,
PREFIX/lib/python3.X/dist-packages. Writes its pictures into the folder PELT_TOUR_OUT (default: the
working folder). PELT_TOUR_SIZE sets the image side (default 256) and PELT_TOUR_POINTS the
micropolygon count (default: the scene's).
"""

# %% The default scene: the bunny in fur, as `pelt render` draws it with no argument.
import os
import threading
import time

import numpy as np

import pelt

out = os.environ.get("PELT_TOUR_OUT", ".")
side = int(os.environ.get("PELT_TOUR_SIZE", "256"))
scene = pelt.Scene()  # or pelt.Scene("examples/carpet_spot.json"), or pelt.Scene(a_dict)
scene.set("image.width", side)
scene.set("image.height", side)
if "PELT_TOUR_POINTS" in os.environ:
    scene.set("sampling.count", int(os.environ["PELT_TOUR_POINTS"]))
print("pelt", pelt.__version__, "- scene", scene.file, f"({scene.width}x{scene.height})")

# %% Render: a float32 (height, width, 4) array of linear RGBA.
image = scene.render()
print("final image", image.shape, image.dtype, "mean RGB", image[..., :3].mean(axis=(0, 1)).round(3))
pelt.write_image(os.path.join(out, "tour_final.png"), image)

# %% The layers: the BTF-shaded surface, the micropolygon pattern (gray + coverage) and the final.
layers = scene.render_layers()
coverage = layers["pattern"][..., 1]
print(f"{layers['micropolygons']} micropolygons drawn; pattern coverage {coverage.mean():.3f};",
      f"frame {layers['timings']['total_ms']:.1f} ms")
pelt.write_image(os.path.join(out, "tour_btf.png"), layers["btf"])
# The pattern's gray modulates the BTF around 1: show it as gray over its coverage.
gray = layers["pattern"][..., :1]
pelt.write_image(os.path.join(out, "tour_pattern.png"), np.concatenate([gray / 2, gray / 2, gray / 2, coverage[..., None]], axis=2))

# %% Change any key, exactly as `pelt render --set key=value` does.
scene.set("composite", "per_image")
scene.set("camera.azimuth_deg", 60)
scene.set("micropolygons.size", 0.05)
scene.set_text("lights.0.direction=[-0.4,0.7,0.6]")  # the --set text itself works too
side_view = scene.render()
pelt.write_image(os.path.join(out, "tour_side.png"), side_view)
print("assignments so far:", scene.assignments)

# %% A bad key is a Python exception carrying pelt's message (and the scene stays as it was).
try:
    scene.set("micropolygons.sise", 0.05)
except pelt.InputError as e:
    print("refused:", e)

# %% The sampling points and their tilts as arrays (no unit or BTF loaded for this).
points = scene.points()
tilt_vs_normal = np.degrees(np.arccos(np.clip((points["tilt"] * points["normal"]).sum(axis=1), -1, 1)))
print(f"{len(points['position'])} points; tilt from the normal: mean {tilt_vs_normal.mean():.1f} deg")

# %% Material units and BTFs.
unit = pelt.load_unit(os.path.join(pelt.data_dir(), "units", "fur"))
for v in unit["views"]:
    print(f"  unit view theta {v['theta_deg']:5.1f} deg: {v['image'].shape[1]}x{v['image'].shape[0]},",
          f"coverage {v['image'][..., 1].mean():.2f}")
btf = pelt.load_btf(os.path.join(pelt.data_dir(), "btf", "fur.pbtf"))
print(f"BTF: {btf.k}x{btf.k} texels, {len(btf.views)} views x {len(btf.lights)} lights;",
      "rgb at view (30, 0), light (45, 180):", np.round(btf.eval((30, 0), (45, 180)), 4))

# %% Rendering releases the GIL: other Python threads run while a frame renders.
ticks = []
worker = threading.Thread(target=scene.render)
worker.start()
while worker.is_alive():
    ticks.append(time.perf_counter())
    time.sleep(0.002)
worker.join()
print(f"the main thread ran {len(ticks)} times while the frame rendered")
