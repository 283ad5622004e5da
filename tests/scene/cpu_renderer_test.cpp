#include <pelt/core/parallel.h>
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

#include <gtest/gtest.h>

#include "testing.h"

namespace pelt {
namespace {

SceneDesc small_scene(std::vector<std::string> sets = {}) {
  sets.push_back("image.width=160");
  sets.push_back("image.height=160");
  return parse_scene(std::filesystem::path(PELT_SOURCE_DIR) / "examples/bunny_fur.json", sets);
}

double coverage(const Image& img) {
  double c = 0;
  for (size_t i = 0; i < img.pixel_count(); ++i) c += img.data()[i * img.channels() + img.channels() - 1];
  return c / double(img.pixel_count());
}

}  // namespace

TEST(Renderer, DefaultSceneRendersFiniteFur) {
  const Scene scene(small_scene());
  CpuRenderer r(scene);
  ASSERT_NE(scene.unit(), nullptr);
  const Frame f = r.render(scene.camera());
  EXPECT_GT(f.micropolygons, 1000u);
  EXPECT_LT(f.micropolygons, scene.points().size());  // back faces culled
  for (float v : f.final.data()) ASSERT_TRUE(std::isfinite(v));
  const double cov = coverage(f.pattern);
  EXPECT_GT(cov, 0.1);
  EXPECT_LT(cov, 0.6);
}

TEST(Renderer, MultithreadedImageIsBitIdentical) {
  for (const char* mode : {"per_pixel", "per_image"}) {
    const Scene scene(small_scene({std::string("composite=") + mode}));
    CpuRenderer r(scene);
    set_thread_count(1);
    const Frame a = r.render(scene.camera());
    set_thread_count(2);
    const Frame b = r.render(scene.camera());
    set_thread_count(3);
    const Frame c = r.render(scene.orbit(0, 160, 160));
    set_thread_count(0);
    EXPECT_EQ(a.final.data(), b.final.data()) << mode;
    EXPECT_EQ(a.final.data(), c.final.data()) << mode;
    EXPECT_EQ(a.pattern.data(), b.pattern.data()) << mode;
  }
}

TEST(Renderer, SceneWithoutUnitDrawsTheShadedMesh) {
  const Scene scene(small_scene({"unit.path=null", "btf.path=null"}));
  CpuRenderer r(scene);
  EXPECT_EQ(scene.unit(), nullptr);
  const Frame f = r.render(scene.camera());
  EXPECT_TRUE(f.pattern.empty());
  EXPECT_EQ(f.micropolygons, 0u);
  EXPECT_GT(coverage(f.surface), 0.1);
}

}  // namespace pelt
