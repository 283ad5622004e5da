// The complete pipeline end to end: layers, compositing modes, golden images.
#include <pelt/io/image_io.h>
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "testing.h"

namespace fs = std::filesystem;

namespace pelt {
namespace {

fs::path example(const std::string& name) {
  return fs::path(PELT_SOURCE_DIR) / "examples" / (name + ".json");
}

Frame render_example(const std::string& name, std::vector<std::string> sets, int size = 192) {
  sets.push_back("image.width=" + std::to_string(size));
  sets.push_back("image.height=" + std::to_string(size));
  const Scene scene(parse_scene(example(name), sets));
  CpuRenderer r(scene);
  return r.render(scene.camera());
}

}  // namespace

TEST(Pipeline, PerPixelFinalIsTheProductOfTheLayersWritten) {
  testing::TempDir tmp;
  const auto r =
      testing::run_pelt("render " + example("bunny_fur").string() + " --width 128 --height 128 -o " +
                        (tmp / "out.png").string() + " --layers " + (tmp / "layers").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("pelt: wrote"), std::string::npos);
  const Image pattern = read_image_data(tmp / "layers/pattern.png");  // gray is written sRGB-encoded
  // The gray modulates around 1 (unit.normalize): exact in the EXR, clamped in the PNG.
  const Image pattern_exr = read_image(tmp / "layers/pattern.exr");
  ASSERT_GE(pattern_exr.channels(), 1);  // EXR is read as RGBA: gray in channel 0
  const Image btf = read_image(tmp / "layers/btf.png");
  const Image final = read_image(tmp / "layers/final.png");
  const Image out = read_image(tmp / "out.png");
  ASSERT_EQ(pattern.channels(), 2);
  ASSERT_EQ(final.data(), out.data());
  const SceneDesc desc = parse_scene(example("bunny_fur"));
  const Vec4 bg = desc.image.background;
  int checked = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      const float cov = pattern.at(x, y, 1), gray = pattern_exr.at(x, y, 0);
      if (btf.at(x, y, 3) < 1) continue;  // the silhouette fill is not in btf.png
      for (int c = 0; c < 3; ++c) {
        const float expect = cov * btf.at(x, y, c) * gray + (1 - cov) * bg[c];
        // 8-bit quantisation of three images: a few codes in sRGB.
        ASSERT_NEAR(linear_to_srgb(final.at(x, y, c)), linear_to_srgb(expect), 4.0f / 255.0f)
            << x << "," << y;
      }
      ++checked;
    }
  EXPECT_GT(checked, 2000);
}

TEST(Pipeline, PerImageAgreesWithPerPixelAwayFromSilhouettesAndDiffersAtThem) {
  const Frame pp = render_example("bunny_fur", {"btf.offset=0"}, 256);
  const Frame pi = render_example("bunny_fur", {"composite=per_image", "btf.offset=0"}, 256);
  // Interior: pixels whose 5x5 neighbourhood is fully covered by the surface in both.
  const int W = 256, H = 256, R = 2;
  double interior = 0, boundary = 0;
  int ni = 0, nb = 0;
  for (int y = R; y < H - R; ++y)
    for (int x = R; x < W - R; ++x) {
      int covered = 0;
      for (int dy = -R; dy <= R; ++dy)
        for (int dx = -R; dx <= R; ++dx) covered += pp.surface.at(x + dx, y + dy, 3) > 0;
      double d = 0;
      for (int c = 0; c < 3; ++c) d += std::abs(pp.final.at(x, y, c) - pi.final.at(x, y, c));
      d /= 3;
      if (covered == (2 * R + 1) * (2 * R + 1))
        interior += d, ++ni;
      else if (covered > 0)
        boundary += d, ++nb;
    }
  ASSERT_GT(ni, 5000);
  ASSERT_GT(nb, 300);
  interior /= ni, boundary /= nb;
  // Stated tolerance: the two modes differ by at most 0.06 (linear) on average inside the body,
  // where they differ only by per-micropolygon vs per-pixel shading; at occluding boundaries the
  // per-pixel product reads the surface behind or beside the strand, so the difference is larger.
  EXPECT_LT(interior, 0.06);
  EXPECT_GT(boundary, 1.5 * interior);
  // Per image: some tints were computed at the point itself (hidden in the surface layer).
  EXPECT_GT(pi.tints_computed_at_point, 0u);
}

// Golden images: small renders compared with tests/reference/*.png (PSNR >= 40 dB). Run with
// PELT_UPDATE_GOLDEN=1 to rewrite the references after an intended change, and look at them.
class Golden : public ::testing::TestWithParam<std::string> {};

TEST_P(Golden, MatchesReference) {
  const std::string name = GetParam();
  const Frame f = render_example(name, {}, 128);
  const fs::path ref = fs::path(PELT_SOURCE_DIR) / "tests/reference" / (name + ".png");
  if (std::getenv("PELT_UPDATE_GOLDEN")) {
    write_png(ref, f.final);
    GTEST_SKIP() << "updated " << ref;
  }
  ASSERT_TRUE(fs::exists(ref)) << ref << " is missing: run with PELT_UPDATE_GOLDEN=1";
  // Compare through the same 8-bit encoding the reference went through.
  testing::TempDir tmp;
  write_png(tmp / "now.png", f.final);
  EXPECT_TRUE(testing::matches_golden(name, read_image(tmp / "now.png"), read_image(ref), 40.0)) << ref;
}

INSTANTIATE_TEST_SUITE_P(Examples, Golden,
                         ::testing::Values("bunny_fur", "fig5b_pattern", "fig6_btf", "fig8_per_image",
                                           "carpet_spot", "towel_torus"));

}  // namespace pelt

namespace pelt {

TEST(Pipeline, HalfRateShadingMatchesPerPixel) {
  const Frame full = render_example("fig6_btf", {"btf.shading_rate=1"}, 256);
  const Frame half = render_example("fig6_btf", {"btf.shading_rate=2"}, 256);
  EXPECT_EQ(full.surface.data().size(), half.surface.data().size());
  for (size_t i = 0; i < full.surface.pixel_count(); ++i)
    ASSERT_EQ(full.surface.data()[i * 4 + 3], half.surface.data()[i * 4 + 3]);  // same coverage
  EXPECT_GE(testing::psnr(full.final, half.final), 40.0);
}

TEST(Pipeline, LatticeShadingMatchesPerPixel) {
  const Frame full = render_example("fig6_btf", {"btf.shading_rate=1"}, 256);
  for (const char* rate : {"btf.shading_rate=4", "btf.shading_rate=8"}) {
    const Frame lattice = render_example("fig6_btf", {rate}, 256);
    for (size_t i = 0; i < full.surface.pixel_count(); ++i)
      ASSERT_EQ(full.surface.data()[i * 4 + 3], lattice.surface.data()[i * 4 + 3]) << rate;  // same coverage
    EXPECT_GE(testing::psnr(full.final, lattice.final), 40.0) << rate;
  }
}

}  // namespace pelt
