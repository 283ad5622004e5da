// The GL backend against the CPU path: the same scene, the same camera, the final images compared
// (PSNR on the sRGB-encoded colour, as the PNG files show it) and the coverage masks (pixels the
// pattern, or without a unit the surface, covers at all) compared pixel by pixel.
#include "gl_testing.h"

#ifdef PELT_HAVE_GL
#include <pelt/btf/btf.h>
#include <pelt/btf/pbtf.h>
#include <pelt/gl/gl_renderer.h>
#include <pelt/io/hdr.h>
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

#include "testing.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace pelt::gl {
namespace {

constexpr float kMinPsnr = 35.0f;       // dB, issue 10
constexpr float kMinMaskAgree = 0.99f;  // fraction of pixels

struct Parity {
  double psnr = 0, mask_agree = 0;
  size_t mps_cpu = 0, mps_gl = 0;
};

double mask_agreement(const Frame& a, const Frame& b) {
  const Image& ma = a.pattern.empty() ? a.surface : a.pattern;
  const Image& mb = b.pattern.empty() ? b.surface : b.pattern;
  const int ca = ma.channels() - 1, cb = mb.channels() - 1;
  size_t agree = 0;
  for (int y = 0; y < ma.height(); ++y)
    for (int x = 0; x < ma.width(); ++x) agree += (ma.at(x, y, ca) > 0) == (mb.at(x, y, cb) > 0);
  return double(agree) / double(ma.pixel_count());
}

Parity compare(const SceneDesc& desc, const char* label, int size = 256) {
  // The GPU shades every surface pixel; the CPU's 2x2 shading shortcut is an approximation of
  // its own (tested against per-pixel shading in pipeline_test.cpp), so the port is compared
  // with the CPU shading per pixel too.
  SceneDesc per_pixel = desc;
  per_pixel.btf.shading_rate = 1;
  const Scene scene(per_pixel);
  CpuRenderer cpu(scene);
  const Camera cam = scene.camera(size, size);
  const Frame fc = cpu.render(cam);
  GlRenderer gl(gl_scene(scene));
  const Frame fg = gl.render(cam);
  EXPECT_EQ(fc.final.width(), fg.final.width());
  EXPECT_EQ(fc.pattern.channels(), fg.pattern.channels()) << label;
  Parity p;
  p.psnr = pelt::testing::psnr(fc.final, fg.final);
  p.mask_agree = mask_agreement(fc, fg);
  p.mps_cpu = fc.micropolygons, p.mps_gl = fg.micropolygons;
  std::printf("parity %-34s PSNR %5.1f dB, masks agree %.4f, micropolygons cpu %zu gl %zu\n", label, p.psnr,
              p.mask_agree, p.mps_cpu, p.mps_gl);
  EXPECT_GE(p.psnr, kMinPsnr) << label;
  EXPECT_GE(p.mask_agree, kMinMaskAgree) << label;
  // Culling is the same test on both sides; points exactly on the edge may go either way.
  EXPECT_NEAR(double(p.mps_gl), double(p.mps_cpu), 2.0 + 1e-3 * double(p.mps_cpu)) << label;
  return p;
}

// A synthetic anisotropic BTF: coloured texels, diffuse falloff and a highlight that follows the
// strand direction (the local x axis), on the UBO2003 sampling.
fs::path write_test_btf(const fs::path& dir, int k) {
  LowPassBtf b(ubo2003_directions(), ubo2003_directions(), k);
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const Vec3 albedo(0.55f + 0.3f * float(i) / float(k), 0.4f + 0.2f * float(j) / float(k), 0.3f);
      for (int v = 0; v < b.view_count(); ++v)
        for (int l = 0; l < b.light_count(); ++l) {
          const Vec3 vd = b.views()[size_t(v)].vector(), ld = b.lights()[size_t(l)].vector();
          const Vec3 h = glm::normalize(vd + ld);
          const float spec = std::pow(std::sqrt(std::max(0.0f, 1.0f - h.x * h.x)), 40.0f);
          b.set_sample(i, j, v, l, albedo * (0.1f + 0.9f * ld.z) + Vec3(0.5f * spec * ld.z));
        }
    }
  const fs::path path = dir / ("test_k" + std::to_string(k) + ".pbtf");
  write_pbtf(path, b);
  return path;
}

SceneDesc fur_scene(const fs::path& btf = {}) {
  SceneDesc d = parse_scene_text(R"({"mesh": "meshes/bunny.obj", "unit": {"path": "units/fur"},
      "sampling": {"count": 6000}, "tilt": {"mode": "toward", "point": [0.75, -0.2, 0.0], "elevation_deg": 30,
      "jitter_deg": 8}, "image": {"width": 256, "height": 256}})",
                                 "<parity>", pelt::testing::data_dir());
  d.btf.path = btf;
  return d;
}

}  // namespace

TEST(GlParity, DefaultScene) {
  PELT_REQUIRE_GL();
  compare(parse_scene(default_scene_path()), "default scene (examples/bunny_fur.json)");
}

TEST(GlParity, Examples) {
  PELT_REQUIRE_GL();
  const fs::path dir = fs::path(PELT_SOURCE_DIR) / "examples";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    SceneDesc d = parse_scene(e.path());
    // Keep llvmpipe quick: at most 20,000 points at 256 x 256.
    d.sampling.count = std::min<int64_t>(d.sampling.count, 20000);
    compare(d, ("examples/" + e.path().filename().string()).c_str());
    ++n;
  }
  EXPECT_GT(n, 0);
}

TEST(GlParity, FurWithoutBtfBothCompositeModes) {
  PELT_REQUIRE_GL();
  SceneDesc d = fur_scene();
  compare(d, "fur, white surface, per pixel");
  d.composite = CompositeMode::PerImage;
  compare(d, "fur, white surface, per image");
}

TEST(GlParity, FurWithBtfPerPixelAndPerImage) {
  PELT_REQUIRE_GL();
  pelt::testing::TempDir tmp;
  SceneDesc d = fur_scene(write_test_btf(tmp.path(), 4));
  compare(d, "fur + BTF (K=4), per pixel");
  d.composite = CompositeMode::PerImage;
  compare(d, "fur + BTF (K=4), per image");
  d.btf.offset = 0.02f;  // the offset surface: hidden points computed at the point
  compare(d, "fur + BTF, offset, per image");
  d.composite = CompositeMode::PerPixel;
  compare(d, "fur + BTF, offset, per pixel");
}

TEST(GlParity, BundledFurBtf) {
  PELT_REQUIRE_GL();
  SceneDesc d = fur_scene(pelt::testing::data_dir() / "btf/fur.pbtf");
  compare(d, "fur + bundled fur.pbtf, per pixel");
  d.composite = CompositeMode::PerImage;
  compare(d, "fur + bundled fur.pbtf, per image");
}

// The pattern over its local mean (pattern.local_mean, on by default): off, and on at a size no
// block divides (partial blocks at the right and bottom edges; the GL image's rows run the
// other way) and with larger blocks.
TEST(GlParity, LocalMean) {
  PELT_REQUIRE_GL();
  SceneDesc d = fur_scene(pelt::testing::data_dir() / "btf/fur.pbtf");
  d.pattern.local_mean = 0.0f;
  compare(d, "fur + fur.pbtf, no local mean");
  d.pattern.local_mean = 0.25f;
  compare(d, "fur + fur.pbtf, local mean, 250 px", 250);
  d.pattern.local_mean = 1.0f;
  compare(d, "fur + fur.pbtf, local mean 1, 250 px", 250);
}

TEST(GlParity, BtfSurfaceAloneWithPointLight) {
  PELT_REQUIRE_GL();
  pelt::testing::TempDir tmp;
  SceneDesc d = fur_scene(write_test_btf(tmp.path(), 1));
  d.unit.path.clear();
  d.lights = {LightDesc{},
              LightDesc{LightType::Point, Vec3(0), Vec3(-0.3f, 0.4f, 0.5f), Vec3(0.1f, 0.1f, 0.2f)}};
  compare(d, "BTF surface alone, two lights");
}

TEST(GlParity, VariantsOfTheCreationAndSelection) {
  PELT_REQUIRE_GL();
  SceneDesc d = fur_scene();
  d.unit.select = UnitSelect::Blend;
  compare(d, "blended views");
  d = fur_scene();
  d.unit.path = pelt::testing::data_dir() / "units/fur_aniso";
  compare(d, "anisotropic unit");
  d.unit.select = UnitSelect::Blend;
  compare(d, "anisotropic unit, blended");
  d = fur_scene();
  d.micropolygons.anchor = Anchor::Base;
  d.micropolygons.cull_backfacing = false;
  d.micropolygons.depth_prepass = false;
  d.image.background = Vec4(0, 0, 0, 0);
  compare(d, "base anchor, no culling, no prepass, transparent");
  d = fur_scene();
  d.tilt.elevation_deg = 85;  // tilts near the normal: the second rule and its blend band
  d.camera.elevation_deg = 60;
  d.camera.projection = Projection::Orthographic;
  compare(d, "second rule, orthographic");
  d = fur_scene();
  d.pattern.thresholds = {0.2f, 0.35f, 0.5f, 0.65f, 0.8f};
  d.pattern.body_gray = -1;
  compare(d, "five thresholds, no body gray");
  d = fur_scene();
  d.pattern.threshold_jitter = 0.3f;  // the same hash in GLSL
  compare(d, "threshold jitter");
  d.micropolygons.anchor = Anchor::Center;
  d.micropolygons.prepass_inset = 0.5f;
  d.micropolygons.cull_margin_deg = 0.0f;
  compare(d, "the paper's anchoring and culling");
}

// Shadow maps on both backends (the GPU reads the scene's maps): a side light whose body shadow
// falls on the visible side, through Lambert, the BTF surface with a point light, and fur per
// pixel and per image (the tints at hidden points, build.comp). The GL image must change with
// shadows, as much as the CPU's does.
TEST(GlParity, Shadowed) {
  PELT_REQUIRE_GL();
  pelt::testing::TempDir tmp;
  const fs::path btf = write_test_btf(tmp.path(), 4);
  LightDesc side;
  side.direction = glm::normalize(Vec3(0.9f, 0.35f, -0.3f));
  LightDesc point;
  point.type = LightType::Point;
  point.position = Vec3(-1.2f, 0.6f, 0.4f);
  point.color = Vec3(2.0f);
  SceneDesc d = fur_scene();
  d.unit.path.clear();
  d.lights = {side};
  d.camera.azimuth_deg = 60;
  compare(d, "bare mesh, Lambert, shadowed");
  // The shadows reach the GL image: against the same scene unshadowed, both backends move alike.
  {
    SceneDesc off = d;
    off.shadows.enabled = false;
    off.btf.shading_rate = d.btf.shading_rate = 1;
    const Scene on_scene(d), off_scene(off);
    const Camera cam = on_scene.camera(256, 256);
    const Frame g_on = GlRenderer(gl_scene(on_scene)).render(cam);
    const Frame g_off = GlRenderer(gl_scene(off_scene)).render(cam);
    const Frame c_on = CpuRenderer(on_scene).render(cam);
    const Frame c_off = CpuRenderer(off_scene).render(cam);
    // Pixels the shadows darken by more than 0.02 (linear red).
    auto darkened = [](const Image& lit, const Image& unlit) {
      size_t n = 0;
      for (int y = 0; y < lit.height(); ++y)
        for (int x = 0; x < lit.width(); ++x) n += lit.at(x, y, 0) < unlit.at(x, y, 0) - 0.02f;
      return double(n);
    };
    const double gl_dark = darkened(g_on.final, g_off.final), cpu_dark = darkened(c_on.final, c_off.final);
    std::printf("pixels shadowed: GL %.0f, CPU %.0f of %d\n", gl_dark, cpu_dark, 256 * 256);
    EXPECT_GT(cpu_dark, 200.0);  // 360 here: the body covers about a quarter of the image
    EXPECT_NEAR(gl_dark, cpu_dark, 0.02 * cpu_dark);
  }
  d = fur_scene(btf);
  d.unit.path.clear();
  d.lights = {side, point};
  compare(d, "BTF surface, side + point light, shadowed");
  d = fur_scene(btf);
  d.lights = {side};
  d.camera.azimuth_deg = 60;
  compare(d, "fur + BTF, shadowed, per pixel");
  d.composite = CompositeMode::PerImage;
  d.btf.offset = 0.02f;
  compare(d, "fur + BTF, shadowed, per image");
}

// The fur's opacity maps (render/fur_shadow.h) reach the GL image: against the same scene with
// shadows.fur off, both backends darken the same pixels, and the two images with them agree.
TEST(GlParity, FurShadows) {
  PELT_REQUIRE_GL();
  pelt::testing::TempDir tmp;
  SceneDesc d = fur_scene(write_test_btf(tmp.path(), 4));
  LightDesc back;
  back.direction = glm::normalize(Vec3(0.8f, -0.2f, -0.55f));
  d.lights = {back};
  d.btf.shading_rate = 1;
  compare(d, "fur + BTF, fur shadows");
  SceneDesc off = d;
  off.shadows.fur = false;
  const Scene on_scene(d), off_scene(off);
  ASSERT_NE(on_scene.lights().at(0).shadow->fur(), nullptr);
  const Camera cam = on_scene.camera(256, 256);
  const Frame g_on = GlRenderer(gl_scene(on_scene)).render(cam);
  const Frame g_off = GlRenderer(gl_scene(off_scene)).render(cam);
  const Frame c_on = CpuRenderer(on_scene).render(cam);
  const Frame c_off = CpuRenderer(off_scene).render(cam);
  // Pixels the fur's shadow darkens by more than 0.01 (linear red), and by how much in all.
  auto darkened = [](const Image& lit, const Image& unlit, double& sum) {
    size_t n = 0;
    sum = 0;
    for (int y = 0; y < lit.height(); ++y)
      for (int x = 0; x < lit.width(); ++x) {
        const float drop = unlit.at(x, y, 0) - lit.at(x, y, 0);
        n += drop > 0.01f, sum += drop;
      }
    return double(n);
  };
  double gl_sum = 0, cpu_sum = 0;
  const double gl_dark = darkened(g_on.final, g_off.final, gl_sum);
  const double cpu_dark = darkened(c_on.final, c_off.final, cpu_sum);
  std::printf("pixels the fur shadows: GL %.0f (sum %.2f), CPU %.0f (sum %.2f) of %d\n", gl_dark, gl_sum,
              cpu_dark, cpu_sum, 256 * 256);
  EXPECT_GT(cpu_dark, 100.0);
  EXPECT_NEAR(gl_dark, cpu_dark, 0.1 * cpu_dark);
  EXPECT_NEAR(gl_sum, cpu_sum, 0.1 * cpu_sum);
}

TEST(GlParity, LambertMesh) {
  PELT_REQUIRE_GL();
  SceneDesc d = fur_scene();
  d.unit.path.clear();
  compare(d, "bare mesh, Lambert");
}

// Environment light on both backends: the BTF's response (A, D) and the prefiltered map on the
// GPU against the CPU's, through the surface pass and the per-image tints, and Lambert's
// irradiance; seen from behind, where only the environment lights the body.
TEST(GlParity, EnvironmentLit) {
  PELT_REQUIRE_GL();
  pelt::testing::TempDir tmp;
  // A sky image with a bright warm patch off to one side.
  Image sky(48, 24, 3);
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 48; ++x) {
      const float up = 1.0f - float(y) / 23.0f,
                  glow = std::exp(-0.02f * float((x - 12) * (x - 12) + (y - 8) * (y - 8)));
      sky.at(x, y, 0) = 0.2f + 0.3f * up + 3.0f * glow;
      sky.at(x, y, 1) = 0.25f + 0.35f * up + 2.0f * glow;
      sky.at(x, y, 2) = 0.3f + 0.6f * up + 0.5f * glow;
    }
  write_hdr(tmp / "sky.hdr", sky);
  LightDesc image_env;
  image_env.type = LightType::Environment;
  image_env.environment = EnvironmentKind::Image;
  image_env.image = tmp / "sky.hdr";
  image_env.rotation_deg = 40;
  LightDesc sky_env = image_env;
  sky_env.environment = EnvironmentKind::Sky;
  sky_env.zenith = Vec3(0.3f, 0.45f, 0.9f), sky_env.horizon = Vec3(0.9f, 0.8f, 0.7f),
  sky_env.ground = Vec3(0.1f);
  LightDesc constant_env = image_env;
  constant_env.environment = EnvironmentKind::Constant;
  constant_env.color = Vec3(0.5f, 0.45f, 0.4f);

  const fs::path btf = write_test_btf(tmp.path(), 4);
  SceneDesc d = fur_scene(btf);
  d.unit.path.clear();
  d.camera.azimuth_deg = 150;
  d.lights = {LightDesc{}, sky_env};
  compare(d, "BTF surface, sky, from behind");
  d.lights = {LightDesc{}, image_env};
  compare(d, "BTF surface, HDR image, from behind");
  d = fur_scene(btf);
  d.lights = {LightDesc{}, constant_env};
  d.composite = CompositeMode::PerImage;
  d.btf.offset = 0.02f;  // hidden points shaded at the point (build.comp)
  compare(d, "fur + BTF, constant environment, per image");
  d = fur_scene(pelt::testing::data_dir() / "btf/fur.pbtf");
  d.lights = {LightDesc{}, image_env};
  d.camera.azimuth_deg = 200;
  compare(d, "fur + fur.pbtf, HDR image, per pixel");
  d.unit.path.clear();
  d.btf.path.clear();
  compare(d, "bare mesh, Lambert, HDR image");
}

// The one-draw layered scheme gives the same image as K separate passes.
TEST(GlPattern, LayeredDrawEqualsKPasses) {
  PELT_REQUIRE_GL();
  const Scene scene(fur_scene());
  GlRenderer gl(gl_scene(scene));
  if (!gl.layered()) GTEST_SKIP() << "no gl_Layer in vertex shaders on this driver";
  const Camera cam = scene.camera(200, 160);
  const Frame one = gl.render(cam);
  gl.scene().pattern.single_traversal = false;
  const Frame k = gl.render(cam);
  EXPECT_EQ(one.pattern.data(), k.pattern.data());
  EXPECT_EQ(one.final.data(), k.final.data());
}

// Rendering twice gives the same image (no state leaks between frames), and a second camera
// size reallocates cleanly.
TEST(GlPattern, RepeatableAcrossFramesAndSizes) {
  PELT_REQUIRE_GL();
  const Scene scene(fur_scene());
  GlRenderer gl(gl_scene(scene));
  const Frame a = gl.render(scene.camera(128, 128));
  const Frame b = gl.render(scene.camera(96, 64));
  const Frame c = gl.render(scene.camera(128, 128));
  EXPECT_EQ(b.final.width(), 96);
  EXPECT_EQ(b.final.height(), 64);
  EXPECT_EQ(a.final.data(), c.final.data());
  EXPECT_GT(a.micropolygons, 0u);
}

}  // namespace pelt::gl
#endif
