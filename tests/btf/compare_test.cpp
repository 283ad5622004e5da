// compare_btfs: the luminance of one BTF against another over the direction pairs both hold.
#include <pelt/btf/compare.h>

#include <gtest/gtest.h>

#include <cmath>

namespace pelt {
namespace {

TEST(BtfCompare, MatchesDirectionsAveragesTexelsAndFloorsDarkValues) {
  // A: K = 2, views (0, 0) and (30, 90); B: K = 1, views (30, 450) (= (30, 90)) and (60, 0).
  LowPassBtf a({{0, 0}, {30, 90}}, {{0, 0}, {30, 270}}, 2), b({{30, 450}, {60, 0}}, {{30, 270}, {0, 123}}, 1);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      a.set_sample(i, j, 1, 0, Vec3(i + j == 0 ? 0.4f : 0.0f));  // texel mean 0.1
      a.set_sample(i, j, 1, 1, Vec3(0.0f));                      // black
    }
  b.set_sample(0, 0, 0, 1, Vec3(0.05f));  // light (0, 123) is (0, 0)
  b.set_sample(0, 0, 0, 0, Vec3(0.0f));
  const BtfComparison c = compare_btfs(a, b, 1e-3f);
  EXPECT_EQ(c.common_views, 1u);
  EXPECT_EQ(c.common_lights, 2u);
  // (30, 90) x (0, 0): 0.1 against 0.05; (30, 90) x (30, 270): both black, skipped.
  EXPECT_EQ(c.skipped, 1u);
  EXPECT_EQ(c.clamped, 0u);
  ASSERT_EQ(c.overall.pairs, 1u);
  EXPECT_NEAR(c.overall.ratio(), 2.0, 1e-5);
  EXPECT_NEAR(c.overall.mean_abs_log(), std::log(2.0), 1e-5);
  ASSERT_EQ(c.by_light_theta.size(), 1u);
  EXPECT_EQ(c.by_light_theta[0].label, "0");
  ASSERT_EQ(c.by_view_theta.size(), 1u);
  EXPECT_EQ(c.by_view_theta[0].label, "30");
  EXPECT_EQ(c.by_azimuth[0].label, "normal");
  EXPECT_EQ(c.by_azimuth[0].pairs, 1u);
  // One black value against a lit one is raised to the floor, so it counts finitely.
  b.set_sample(0, 0, 0, 0, Vec3(0.01f));
  const BtfComparison d = compare_btfs(a, b, 1e-3f);
  EXPECT_EQ(d.skipped, 0u);
  EXPECT_EQ(d.clamped, 1u);
  ASSERT_EQ(d.overall.pairs, 2u);
  EXPECT_NEAR(d.by_azimuth[4].ratio(), 0.1, 1e-5);  // (30, 90) against (30, 270): opposite
  EXPECT_EQ(d.by_azimuth[4].label, "135-180");
  EXPECT_NEAR(d.overall.ratio(), std::sqrt(2.0 * 0.1), 1e-5);
}

TEST(BtfCompare, NoCommonPairsLeavesTheComparisonEmpty) {
  const LowPassBtf a({{0, 0}}, {{0, 0}}, 1), b({{15, 0}}, {{0, 0}}, 1);
  const BtfComparison c = compare_btfs(a, b);
  EXPECT_EQ(c.overall.pairs, 0u);
  EXPECT_TRUE(std::isnan(c.overall.ratio()));
}

}  // namespace
}  // namespace pelt
