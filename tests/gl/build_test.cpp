// The GPU's micropolygon build (build.comp) against build_micropolygons() with the unit's view
// selection: corners, image choice and weights, mip level, rule, and per-image tints.
#include "gl_testing.h"

#ifdef PELT_HAVE_GL
#include <pelt/gl/gl_renderer.h>
#include <pelt/material/view_select.h>
#include <pelt/render/composite.h>
#include <pelt/render/unit_selector.h>
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

#include "testing.h"

namespace pelt::gl {
namespace {

SceneDesc scene(const char* unit, UnitSelect select, float elevation) {
  SceneDesc d = parse_scene_text(R"({"mesh": "meshes/bunny.obj", "sampling": {"count": 4000},
      "tilt": {"mode": "toward", "point": [0.75, -0.2, 0.0], "jitter_deg": 8}})",
                                 "<build>", pelt::testing::data_dir());
  d.unit.path = pelt::testing::data_dir() / "units" / unit;
  d.unit.select = select;
  d.tilt.elevation_deg = elevation;
  return d;
}

void check(const SceneDesc& d, const char* label) {
  const Scene scene(d);
  GlRenderer gl(gl_scene(scene));
  const Camera cam = scene.camera(192, 160);
  gl.draw(cam);
  const std::vector<Micropolygon> g = gl.read_micropolygons();
  std::vector<Micropolygon> c;
  const SurfacePoints& p = scene.points();
  build_micropolygons(p.position.data(), p.normal.data(), p.tilt.data(), p.size(), cam, scene.micropolygons(),
                      UnitSelector(*scene.unit(), d.unit.select), c);
  ASSERT_NEAR(double(g.size()), double(c.size()), 2.0) << label;
  const float L = scene.micropolygons().height;
  size_t gi = 0, compared = 0, choice_differs = 0, second = 0, corner_differs = 0;
  float worst = 0;
  for (const Micropolygon& mc : c) {
    while (gi < g.size() && g[gi].id < mc.id) ++gi;
    if (gi == g.size() || g[gi].id != mc.id) continue;  // culled on one side only (n·v ≈ 0)
    const Micropolygon& mg = g[gi];
    ++compared;
    second += mc.second_rule;
    EXPECT_EQ(mc.second_rule, mg.second_rule) << label << " point " << mc.id;
    // Float rounding in sin, asin and normalisations: far below a pixel; more only where the
    // tilt is nearly parallel to the view (the edge L / sin α is ill-conditioned there).
    float dist = 0;
    for (int k = 0; k < 4; ++k) dist = std::max(dist, glm::length(mc.corner[k] - mg.corner[k]));
    worst = std::max(worst, dist);
    corner_differs += dist > 1e-3f * L;
    EXPECT_NEAR(mc.lod, mg.lod, 1e-3f) << label << " point " << mc.id;
    bool same = mc.images.count == mg.images.count;
    for (int k = 0; k < mc.images.count && same; ++k) {
      same = mc.images.image[k] == mg.images.image[k] &&
             std::abs(mc.images.weight[k] - mg.images.weight[k]) < 2e-3f;
    }
    choice_differs += !same;
  }
  std::printf(
      "build %-28s %zu micropolygons compared, %zu by the second rule, %zu choices differ, %zu corners "
      "beyond 1e-3 L (largest %.2g L)\n",
      label, compared, second, choice_differs, corner_differs, worst / L);
  // The blend band amplifies llvmpipe's sin/asin rounding (w1 has slope 1/blend): within 2% of L
  // everywhere (a fraction of a pixel at the test's size), within 0.1% for 95% of them.
  EXPECT_LE(corner_differs, compared / 20) << label;
  EXPECT_LT(worst, 0.02f * L) << label;
  EXPECT_GT(compared, c.size() * 99 / 100);
  // Only points within float rounding of a selection boundary may choose differently.
  EXPECT_LE(choice_differs, compared / 500 + 1) << label;
}

}  // namespace

TEST(GlBuild, MatchesTheCpuBuilderNearestAndBlend) {
  PELT_REQUIRE_GL();
  check(scene("fur", UnitSelect::Nearest, 30), "fur, nearest");
  check(scene("fur", UnitSelect::Blend, 30), "fur, blend");
  check(scene("fur_aniso", UnitSelect::Nearest, 30), "fur_aniso, nearest");
  check(scene("fur_aniso", UnitSelect::Blend, 30), "fur_aniso, blend");
  check(scene("fur", UnitSelect::Nearest, 80), "steep tilts (second rule)");
}

// Per-image tints: read from the surface layer where the point is visible, else computed at it.
TEST(GlBuild, PerImageTintsMatchTheCpu) {
  PELT_REQUIRE_GL();
  SceneDesc d = scene("fur", UnitSelect::Nearest, 30);
  d.composite = CompositeMode::PerImage;
  d.unit.path.clear();
  d.unit.path = pelt::testing::data_dir() / "units/fur";
  const Scene scene(d);
  CpuRenderer cpu(scene);
  GlRenderer gl(gl_scene(scene));
  const Camera cam = scene.camera(192, 160);
  const Frame fg = gl.render(cam);
  std::vector<Vec3> tints;
  const std::vector<Micropolygon> mps = gl.read_micropolygons(&tints);
  ASSERT_EQ(tints.size(), mps.size());
  const Frame fc = cpu.render(cam);
  // White shading: every tint is 1 whether read or computed; the counts of hidden points agree.
  for (const Vec3& t : tints) ASSERT_NEAR(t.x, 1.0f, 1e-6f);
  EXPECT_NEAR(double(fg.tints_computed_at_point), double(fc.tints_computed_at_point),
              2.0 + 0.01 * double(fc.tints_computed_at_point));
  EXPECT_GT(fc.tints_computed_at_point, 0u);
}

}  // namespace pelt::gl
#endif
