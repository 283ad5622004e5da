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

namespace pelt {
namespace {
// Mean of the final picture over the pixels the pattern covers fully and the BTF layer was drawn
// at, over the BTF layer's mean there: how much of the BTF's radiance the composite keeps.
double kept_energy(const Frame& f) {
  double fin = 0, btf = 0;
  for (int y = 0; y < f.final.height(); ++y)
    for (int x = 0; x < f.final.width(); ++x) {
      const float* p = f.pattern.pixel(x, y);
      const float* s = f.surface.pixel(x, y);
      if (p[f.pattern.channels() - 1] < 1.0f || s[3] <= 0) continue;
      const float* o = f.final.pixel(x, y);
      fin += o[0] + o[1] + o[2];
      btf += s[0] + s[1] + s[2];
    }
  return btf > 0 ? fin / btf : 0;
}
}  // namespace

// Issue 19's energy check: where the fur is opaque, the product of the two layers keeps the BTF's
// radiance (the unit a mean-1 modulation over its strands; what it loses is the body seen between
// the tufts at half the strands' gray, about a third of the pixels here), where the paper's
// reading (the unit's gray, lit in the unit's own way, times the BTF) loses about half of it.
TEST(Renderer, CompositeKeepsTheBtfEnergyWhereTheFurIsOpaque) {
  const Scene mean1(small_scene());
  const Scene as_stored(small_scene({"unit.normalize=none"}));
  CpuRenderer a(mean1), b(as_stored);
  const double kept = kept_energy(a.render(mean1.camera()));
  const double paper = kept_energy(b.render(as_stored.camera()));
  EXPECT_GT(kept, 0.75);
  EXPECT_LT(kept, 1.1);
  EXPECT_LT(paper, 0.7 * kept) << kept;
}

}  // namespace pelt

namespace pelt {

// The production layers (Frame::want_normal, want_point_id): asked for, they are filled; a
// normal is unit length where the surface is seen and 0 elsewhere; a point id is a whole index
// of a point whose micropolygon can reach the pixel (its root projects within a quad's height),
// and the body between strands or the background is -1. Not asked for, they stay empty and the
// picture is the same bit for bit.
TEST(Renderer, NormalAndPointIdLayers) {
  const Scene scene(small_scene());
  CpuRenderer r(scene);
  const Camera cam = scene.camera();
  Frame plain = r.render(cam);
  EXPECT_TRUE(plain.normal.empty());
  EXPECT_TRUE(plain.point_id.empty());
  Frame f;
  f.want_normal = f.want_point_id = true;
  r.render(cam, f);
  EXPECT_EQ(f.final.data(), plain.final.data());
  ASSERT_EQ(f.normal.channels(), 3);
  ASSERT_EQ(f.point_id.channels(), 1);
  size_t seen = 0, ids = 0, none = 0;
  const float reach_px = 2.0f * scene.micropolygons().height /
                         cam.pixel_size_at(glm::dot(scene.bounds().center() - cam.eye, cam.forward));
  for (int y = 0; y < f.normal.height(); ++y)
    for (int x = 0; x < f.normal.width(); ++x) {
      const float* n = f.normal.pixel(x, y);
      const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (plain.surface.pixel(x, y)[3] > 0) {
        EXPECT_NEAR(len, 1.0f, 1e-3f);
        ++seen;
      } else {
        EXPECT_EQ(len, 0.0f);
      }
      const float id = *f.point_id.pixel(x, y);
      if (id < 0) {
        EXPECT_EQ(id, -1.0f);
        ++none;
        continue;
      }
      ASSERT_EQ(id, std::round(id));
      ASSERT_LT(size_t(id), scene.points().size());
      const Vec3 s = cam.clip_to_screen(cam.to_clip(scene.points().position[size_t(id)]));
      EXPECT_LT(std::hypot(s.x - float(x) - 0.5f, s.y - float(y) - 0.5f), reach_px) << x << "," << y;
      ++ids;
    }
  EXPECT_GT(seen, 1000u);
  EXPECT_GT(ids, 500u);
  EXPECT_GT(none, 1000u);
}

}  // namespace pelt
