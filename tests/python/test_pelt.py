"""Tests of the Python module (CTest: python.module). Run with Debian's python3 and numpy:
PYTHONPATH=build/python PELT_SOURCE_DIR=. PELT_BINARY=build/pelt python3 -m unittest -v test_pelt
"""

import json
import os
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np

import pelt

ROOT = os.environ.get("PELT_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("PELT_BINARY", os.path.join(ROOT, "build", "pelt"))
BUNNY = os.path.join(ROOT, "examples", "bunny_fur.json")
# Small and quick: every test renders at most a few 64 x 64 frames of 3,000 micropolygons.
SMALL = ["image.width=64", "image.height=64", "sampling.count=3000"]


def small_scene(path=BUNNY):
    s = pelt.Scene(path)
    for a in SMALL:
        s.set_text(a)
    return s


class SceneTest(unittest.TestCase):
    def test_render_is_the_cli_render(self):
        # The same scene and the same --set assignments: byte-identical PNG files (the command
        # line's without its metadata chunks; an EXR -o is the multi-layer file, not the image).
        with tempfile.TemporaryDirectory() as tmp:
            cli = os.path.join(tmp, "cli.png")
            sets = SMALL + ["composite=per_image", "camera.azimuth_deg=40"]
            args = [BINARY, "render", BUNNY, "-q", "--metadata", "none", "-o", cli]
            for a in sets:
                args += ["--set", a]
            subprocess.run(args, check=True)
            s = small_scene()
            s.set("composite", "per_image")
            s.set("camera.azimuth_deg", 40)
            img = s.render()
            self.assertEqual(img.shape, (64, 64, 4))
            self.assertEqual(img.dtype, np.float32)
            mine = os.path.join(tmp, "py.png")
            pelt.write_image(mine, img)
            with open(cli, "rb") as a, open(mine, "rb") as b:
                self.assertEqual(a.read(), b.read())

    def test_dict_scene_matches_the_file(self):
        with open(BUNNY) as f:
            d = json.load(f)
        d["image"].update(width=64, height=64)
        d["sampling"]["count"] = 3000
        from_dict = pelt.Scene(d, base_dir=os.path.dirname(BUNNY))
        self.assertEqual(from_dict.file, "<dict>")
        np.testing.assert_array_equal(from_dict.render(), small_scene().render())

    def test_set_changes_the_picture(self):
        s = small_scene()
        before = s.render()
        s.set("image.background", [1, 0, 0, 1])
        after = s.render()
        np.testing.assert_allclose(after[0, 0], [1, 0, 0, 1], atol=1e-6)
        self.assertFalse(np.allclose(before[0, 0], after[0, 0]))
        self.assertIn("image.background=[1,0,0,1]", s.assignments)
        self.assertEqual((s.width, s.height, s.sampling_count), (64, 64, 3000))

    def test_render_size_and_layers(self):
        s = small_scene()
        layers = s.render_layers(width=48, height=32)
        self.assertEqual(layers["final"].shape, (32, 48, 4))
        self.assertEqual(layers["btf"].shape, (32, 48, 4))
        self.assertEqual(layers["pattern"].shape, (32, 48, 2))  # gray + coverage, per pixel
        self.assertGreater(layers["micropolygons"], 0)
        self.assertGreater(layers["timings"]["total_ms"], 0)
        cov = layers["pattern"][..., 1]
        self.assertTrue(0 < cov.mean() < 1)
        self.assertEqual(layers["depth"].shape, (32, 48, 1))
        self.assertEqual(layers["normal"].shape, (32, 48, 3))
        ids = layers["point_id"][..., 0]
        drawn = ids[ids >= 0]
        self.assertGreater(drawn.size, 0)
        self.assertTrue(np.all(drawn == np.round(drawn)))
        self.assertLess(drawn.max(), s.sampling_count)
        # Without a unit there is no pattern layer.
        s.set("unit", None)
        self.assertNotIn("pattern", s.render_layers())

    def test_gl_backend(self):
        # The GL backend (headless EGL; llvmpipe without a GPU) draws the CPU picture closely
        # (tests/gl holds the parity itself); skipped where pelt has no GL or no driver opens.
        s = small_scene()
        cpu = s.render()
        try:
            gl = s.render(backend="gl")
        except RuntimeError as e:
            self.skipTest(f"no GL backend here: {e}")
        self.assertEqual(gl.shape, cpu.shape)
        self.assertLess(float(np.abs(gl - cpu).mean()), 0.01)

    def test_points(self):
        s = small_scene()
        p = s.points()
        self.assertEqual(p["position"].shape, (3000, 3))
        self.assertEqual(p["triangle"].shape, (3000,))
        for key in ("normal", "tilt", "face_normal"):
            np.testing.assert_allclose(np.linalg.norm(p[key], axis=1), 1, atol=1e-4)
        np.testing.assert_allclose(p["bary"].sum(axis=1), 1, atol=1e-5)
        # Seeded: the same points from a built scene and again.
        s.render()
        np.testing.assert_array_equal(s.points()["position"], p["position"])
        s.set("sampling.seed", 7)
        self.assertFalse(np.array_equal(s.points()["position"], p["position"]))

    def test_default_scene(self):
        self.assertTrue(os.path.isfile(pelt.default_scene()))
        self.assertTrue(os.path.isdir(os.path.join(pelt.data_dir(), "units", "fur")))
        self.assertEqual(pelt.Scene().width, 512)

    def test_gil_released_while_rendering(self):
        s = pelt.Scene(BUNNY)
        s.set("sampling.count", 20000)
        span = {}

        def work():
            span["start"] = time.perf_counter()
            s.render(width=256, height=256)
            span["end"] = time.perf_counter()

        t = threading.Thread(target=work)
        ticks = []
        t.start()
        while t.is_alive():
            ticks.append(time.perf_counter())
            time.sleep(0.001)
        t.join()
        a, b = span["start"], span["end"]
        mid = [x for x in ticks if a + 0.25 * (b - a) < x < a + 0.75 * (b - a)]
        self.assertGreater(len(mid), 3, "the main thread did not run while the scene rendered")


class ErrorTest(unittest.TestCase):
    def test_missing_file(self):
        with self.assertRaises(pelt.InputError) as e:
            pelt.Scene("/nonexistent/scene.json")
        self.assertIn("/nonexistent/scene.json", str(e.exception))

    def test_bad_key_and_value(self):
        s = small_scene()
        with self.assertRaises(pelt.InputError) as e:
            s.set("sampling.cuont", 5)
        self.assertIn("cuont", str(e.exception))
        with self.assertRaises(ValueError):
            s.set("sampling.count", -1)
        with self.assertRaises(pelt.UsageError):
            s.set_text("no equals sign")
        # A refused change leaves the scene as it was.
        self.assertEqual(s.sampling_count, 3000)
        with self.assertRaises(pelt.UsageError):
            s.render(backend="vulkan")

    def test_bad_unit_and_btf(self):
        with tempfile.TemporaryDirectory() as tmp:
            with self.assertRaises(pelt.InputError):
                pelt.load_unit(tmp)
            bad = os.path.join(tmp, "bad.pbtf")
            with open(bad, "wb") as f:
                f.write(b"not a pbtf")
            with self.assertRaises(pelt.InputError) as e:
                pelt.load_btf(bad)
            self.assertIn("bad.pbtf", str(e.exception))

    def test_write_image_refuses(self):
        with tempfile.TemporaryDirectory() as tmp:
            with self.assertRaises(pelt.UsageError):
                pelt.write_image(os.path.join(tmp, "x.png"), np.zeros((4, 4, 5), np.float32))
            with self.assertRaises(pelt.InputError):
                pelt.write_image(os.path.join(tmp, "x.bmp"), np.zeros((4, 4, 4), np.float32))
            self.assertEqual(os.listdir(tmp), [])


class DataTest(unittest.TestCase):
    def test_unit(self):
        u = pelt.load_unit(os.path.join(ROOT, "data", "units", "fur"))
        self.assertEqual(u["kind"], "isotropic")
        thetas = sorted(round(v["theta_deg"]) for v in u["views"])
        self.assertEqual(thetas, [10, 40, 90, 130, 160])
        img = u["views"][0]["image"]
        self.assertEqual(img.ndim, 3)
        self.assertEqual(img.shape[2], 2)
        self.assertTrue(0 < img[..., 1].mean() < 1)

    def test_btf_matches_cli_eval(self):
        path = os.path.join(ROOT, "data", "btf", "fur.pbtf")
        b = pelt.load_btf(path)
        self.assertEqual(b.data.shape, (b.k, b.k, len(b.views), len(b.lights), 3))
        out = subprocess.run([BINARY, "btf", "eval", path, "--view", "30,45", "--light", "60,180", "--uv", "0.3,0.7"],
                             check=True, capture_output=True, text=True).stdout.split()
        rgb = b.eval((30, 45), (60, 180), (0.3, 0.7))
        np.testing.assert_allclose(rgb, [float(x) for x in out], atol=2e-6)
        # At a stored direction pair and a texel centre the lookup is the stored sample.
        v, l = b.views[0], b.lights[0]
        centre = (0.5 / b.k, 0.5 / b.k)
        np.testing.assert_allclose(b.eval(v, l, centre), b.data[0, 0, 0, 0], rtol=1e-4, atol=1e-6)


class ExampleTest(unittest.TestCase):
    def test_python_tour_runs(self):
        with tempfile.TemporaryDirectory() as tmp:
            env = dict(os.environ, PELT_TOUR_OUT=tmp, PELT_TOUR_SIZE="48", PELT_TOUR_POINTS="2000")
            r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python_tour.py")],
                               env=env, capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("refused:", r.stdout)
            for name in ("tour_final.png", "tour_btf.png", "tour_pattern.png", "tour_side.png"):
                with open(os.path.join(tmp, name), "rb") as f:
                    self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")


if __name__ == "__main__":
    unittest.main()
