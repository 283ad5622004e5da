// The bounce and the curved horizon through the scene (docs/scene.md, "Light on a curved body"):
// gathered when the scene is built and again when the lights change, off giving the picture
// without them, on only ever adding light.
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

#include <gtest/gtest.h>

#include "testing.h"

namespace pelt {
namespace {

SceneDesc scene_desc(std::vector<std::string> sets = {}) {
  for (const char* s : {"image.width=160", "image.height=160", "sampling.count=3000"}) sets.push_back(s);
  return parse_scene(std::filesystem::path(PELT_SOURCE_DIR) / "examples/bunny_fur.json", sets);
}

double luminance_sum(const Image& img) {
  double sum = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const float* p = img.pixel(x, y);
      sum += 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    }
  return sum;
}

}  // namespace

// The bunny's folds face each other: some vertices gather light, none a negative amount, and the
// points' shading carries the bounce at their barycentrics. Off: nothing gathered.
TEST(BounceScene, GatheredPerVertexAndAtThePoints) {
  const Scene on(scene_desc());
  ASSERT_EQ(on.bounce().size(), on.mesh().positions.size());
  size_t lit = 0;
  for (const Vec3& b : on.bounce()) {
    EXPECT_GE(std::min(b.x, std::min(b.y, b.z)), 0.0f);
    lit += b.y > 1e-3f;
  }
  EXPECT_GT(lit, on.bounce().size() / 50) << "vertices that gather light";
  EXPECT_LT(lit, on.bounce().size()) << "the convex parts gather none";
  size_t points_lit = 0;
  for (const ShadePoint& sp : on.point_shading()) points_lit += sp.bounce.y > 1e-3f;
  EXPECT_GT(points_lit, 0u);
  ASSERT_EQ(on.horizon_lift().size(), on.mesh().positions.size());
  float most = 0;
  for (float l : on.horizon_lift()) most = std::max(most, l);
  EXPECT_GT(most, 0.1f);
  EXPECT_LE(most, kMaxHorizonLift);

  const Scene off(scene_desc({"bounce.enabled=false", "btf.curved_horizon=false"}));
  EXPECT_TRUE(off.bounce().empty());
  EXPECT_TRUE(off.horizon_lift().empty());
}

// Each adds light: the picture with either one is brighter in total than with neither; new
// lights gather the bounce again and the renderers are told (revisions).
TEST(BounceScene, OnlyAddsLightAndFollowsTheLights) {
  const Scene base(scene_desc({"bounce.enabled=false", "btf.curved_horizon=false"}));
  const double l0 = luminance_sum(CpuRenderer(base).render(base.camera()).final);
  for (const char* key : {"bounce.enabled=false", "btf.curved_horizon=false"}) {
    const Scene one(scene_desc({key}));  // the other one on
    const double l1 = luminance_sum(CpuRenderer(one).render(one.camera()).final);
    EXPECT_GT(l1, l0 * 1.002) << "with only " << key;
  }
  Scene s(scene_desc());
  const std::vector<Vec3> before = s.bounce();
  std::vector<LightDesc> lights = s.desc().lights;
  for (LightDesc& l : lights)
    if (l.type == LightType::Directional) l.direction = -l.direction;
  const auto points_rev = s.revisions().points, geometry_rev = s.revisions().geometry;
  s.set_lights(lights);
  EXPECT_NE(s.bounce(), before);
  EXPECT_GT(s.revisions().points, points_rev);
  EXPECT_GT(s.revisions().geometry, geometry_rev);
  EXPECT_EQ(s.surface_geometry().bounce, s.bounce());
}

// The setters the viewer uses give the scene built with those values, bit for bit.
TEST(BounceScene, SettersMatchTheKeys) {
  const Scene built(scene_desc({"bounce.enabled=false", "btf.curved_horizon=false"}));
  Scene s(scene_desc());
  s.set_bounce_enabled(false);
  s.set_curved_horizon(false);
  const Image a = CpuRenderer(built).render(built.camera()).final,
              b = CpuRenderer(s).render(s.camera()).final;
  ASSERT_EQ(a.width(), b.width());
  EXPECT_EQ(a.data(), b.data());
  s.set_bounce_enabled(true);
  s.set_curved_horizon(true);
  const Scene fresh(scene_desc());
  EXPECT_EQ(CpuRenderer(fresh).render(fresh.camera()).final.data(),
            CpuRenderer(s).render(s.camera()).final.data());
}

}  // namespace pelt
