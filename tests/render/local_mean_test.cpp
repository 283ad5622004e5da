// LocalMean (pattern.local_mean): block means, their factors and interpolation, region-by-region
// building, the composite that applies it, the block size for a frame, and what it is for: the
// picture's brightness no longer depends on how much of the fur the pattern covers.
#include <pelt/render/composite.h>
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "testing.h"

namespace pelt {
namespace {

Image pattern_of(int w, int h, const std::function<Vec2(int, int)>& gray_cov) {
  Image p(w, h, 2);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec2 v = gray_cov(x, y);
      p.pixel(x, y)[0] = v.x, p.pixel(x, y)[1] = v.y;
    }
  return p;
}

TEST(LocalMean, AConstantGrayBecomesOne) {
  Image p = pattern_of(20, 12, [](int, int) { return Vec2(0.4f, 1.0f); });
  LocalMean m;
  m.build(p, 4);
  EXPECT_EQ(m.blocks_x(), 5);
  EXPECT_EQ(m.blocks_y(), 3);
  m.apply(p);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 20; ++x) EXPECT_NEAR(p.at(x, y, 0), 1.0f, 1e-5f) << x << " " << y;
}

// Structure finer than a block is kept: stripes of mean 1 stay as they are.
TEST(LocalMean, StructureWithinABlockIsKept) {
  Image p = pattern_of(16, 16, [](int x, int) { return Vec2(x % 2 ? 1.5f : 0.5f, 1.0f); });
  const Image before = p;
  LocalMean m;
  m.build(p, 4);
  m.apply(p);
  for (size_t i = 0; i < p.data().size(); ++i) EXPECT_NEAR(p.data()[i], before.data()[i], 1e-5f);
}

// The mean is over the covered pixels (weighted by coverage); uncovered pixels are left alone and
// a block with no coverage has the factor 1.
TEST(LocalMean, TheMeanIsOverTheCoverage) {
  Image p = pattern_of(8, 4, [](int x, int) { return x < 2 ? Vec2(2.0f, 1.0f) : Vec2(7.0f, 0.0f); });
  LocalMean m;
  m.build(p, 4);
  EXPECT_NEAR(m.mean_at(0, 0).x, 2.0f * 0.5f, 1e-6f);  // gray x coverage over the block's pixels
  EXPECT_NEAR(m.mean_at(0, 0).y, 0.5f, 1e-6f);
  EXPECT_NEAR(m.factor_at_block(0, 0), 0.5f, 1e-6f);
  EXPECT_EQ(m.factor_at_block(1, 0), 1.0f);  // nothing covered
  m.apply(p);
  EXPECT_NEAR(p.at(0, 0, 0), 1.0f * 1.0f, 0.3f);  // near the block's centre: about 1
  EXPECT_EQ(p.at(6, 0, 0), 7.0f);                 // uncovered: unchanged
}

// Between block centres the factor runs linearly; at a centre it is the block's; past the outer
// centres it is the edge block's.
TEST(LocalMean, FactorsInterpolateBetweenBlockCentres) {
  const Image p = pattern_of(16, 4, [](int x, int) { return Vec2(x < 8 ? 0.5f : 0.25f, 1.0f); });
  LocalMean m;
  m.build(p, 8);
  ASSERT_EQ(m.blocks_x(), 2);
  // Block centres at x = 3.5 and 11.5 (pixel centres x + 0.5 = 4 and 12 fall on them at x = 3.5,
  // between pixels): pixel 3 has t = -1/16, pixel 11 t = 15/16 of the way.
  EXPECT_NEAR(m.factor(0, 0), 2.0f, 1e-6f);
  EXPECT_NEAR(m.factor(15, 0), 4.0f, 1e-6f);
  EXPECT_NEAR(m.factor(7, 0), 2.0f + 2.0f * (7.5f / 8.0f - 0.5f), 1e-5f);
  for (int x = 4; x < 12; ++x) EXPECT_LT(m.factor(x - 1, 0), m.factor(x, 0) + 1e-6f);
}

// Built in tile-sized regions (as the pattern pass does) or whole: the same blocks.
TEST(LocalMean, BuiltRegionByRegionEqualsBuiltWhole) {
  const Image p = pattern_of(70, 45, [](int x, int y) {
    return Vec2(0.3f + 0.01f * float((x * 7 + y * 3) % 50), float((x + y) % 3) / 2.0f);
  });
  LocalMean whole, parts;
  whole.build(p, 4);
  parts.start(70, 45, 4);
  for (int y0 = 0; y0 < 45; y0 += 16)
    for (int x0 = 0; x0 < 70; x0 += 16)
      parts.add_region(p, x0, y0, std::min(70, x0 + 16), std::min(45, y0 + 16));
  parts.finish();
  for (int by = 0; by < whole.blocks_y(); ++by)
    for (int bx = 0; bx < whole.blocks_x(); ++bx)
      EXPECT_EQ(whole.factor_at_block(bx, by), parts.factor_at_block(bx, by));
}

// composite_per_pixel with a LocalMean: the pattern normalised in place, and the composite of
// the normalised pattern, bit for bit.
TEST(LocalMean, TheCompositeAppliesItInPlace) {
  const Image pat = pattern_of(
      33, 17, [](int x, int y) { return Vec2(0.2f + 0.05f * float(x % 9), (x + y) % 4 ? 1.0f : 0.0f); });
  Image surf(33, 17, 4);
  for (int y = 0; y < 17; ++y)
    for (int x = 0; x < 33; ++x) {
      float* s = surf.pixel(x, y);
      s[0] = 0.3f, s[1] = 0.5f + 0.01f * float(y), s[2] = 0.2f, s[3] = 1.0f;
    }
  LocalMean m;
  m.build(pat, 4);
  Image a = pat, b = pat, out_a, out_b;
  composite_per_pixel(surf, a, m, Vec4(0.1f, 0.2f, 0.3f, 1.0f), out_a);
  m.apply(b);
  composite_per_pixel(surf, b, Vec4(0.1f, 0.2f, 0.3f, 1.0f), out_b);
  EXPECT_EQ(a.data(), b.data());
  EXPECT_EQ(out_a.data(), out_b.data());
}

TEST(LocalMean, TheBlockIsAPowerOfTwoThatFollowsTheMicropolygonsOnScreen) {
  Bounds box;
  box.extend(Vec3(-1)), box.extend(Vec3(1));
  CameraDesc d;
  d.eye = Vec3(0, 0, 6), d.target = Vec3(0);
  const Camera c256 = make_camera(d, box, 256, 256), c512 = make_camera(d, box, 512, 512);
  const int b256 = local_mean_block_for(c256, box, 0.2f, 0.25f);
  EXPECT_GT(b256, 1);
  EXPECT_EQ(b256 & (b256 - 1), 0) << b256;
  EXPECT_EQ(local_mean_block_for(c512, box, 0.2f, 0.25f), 2 * b256);
  EXPECT_EQ(local_mean_block_for(c512, box, 0.2f, 0.0f), 0);      // off
  EXPECT_EQ(local_mean_block_for(c512, box, 1e-4f, 0.25f), 0);    // under 1.5 pixels
  EXPECT_EQ(local_mean_block_for(c512, box, 100.0f, 0.25f), 64);  // at most 64
}

// What it is for: with it, the picture's brightness is the surface layer's, whatever the
// thresholds and the body gray do to the pattern's coverage; without it they move it.
TEST(LocalMean, TheBrightnessNoLongerDependsOnThePatternsCoverage) {
  auto mean_luminance = [](const std::vector<std::string>& sets) {
    std::vector<std::string> s = sets;
    for (const char* k : {"image.width=320", "image.height=320", "image.background=\"transparent\""})
      s.push_back(k);
    const Scene scene(parse_scene(std::filesystem::path(PELT_SOURCE_DIR) / "examples/bunny_fur.json", s));
    CpuRenderer r(scene);
    const Frame f = r.render(scene.camera());
    double sum = 0, cov = 0;
    for (int y = 0; y < f.final.height(); ++y)
      for (int x = 0; x < f.final.width(); ++x) {
        const float* p = f.final.pixel(x, y);
        sum += p[3] * (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]), cov += p[3];
      }
    return sum / cov;
  };
  const std::vector<std::string> sparse{"pattern.thresholds=[0.5,0.7,0.9]", "pattern.body_gray=0.2"},
      dense{"pattern.thresholds=[0.2,0.3,0.4]", "pattern.body_gray=0.6"};
  auto with = [](std::vector<std::string> s, const char* lm) {
    s.push_back(std::string("pattern.local_mean=") + lm);
    return s;
  };
  const double on = mean_luminance(with(sparse, "0.25")) / mean_luminance(with(dense, "0.25"));
  const double off = mean_luminance(with(sparse, "0")) / mean_luminance(with(dense, "0"));
  std::printf("sparse / dense coverage, mean luminance: %.3f with the local mean, %.3f without\n", on, off);
  EXPECT_NEAR(on, 1.0, 0.06);  // 1.044 when written (0.779 without)
  EXPECT_LT(off, 0.85);
}

}  // namespace
}  // namespace pelt
