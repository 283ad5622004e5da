// A uv-seamed sphere renders as the same sphere without uvs: shading and the offset surface are
// continuous across the seam (geometry/mesh.h, "Seams").
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>
#include <pelt/scene/scene_desc.h>

#include <gtest/gtest.h>

#include "seam_meshes.h"
#include "testing.h"

namespace pelt {
namespace {

// The sphere lit by the default light, drawn as its offset surface (no unit, no BTF: Lambert),
// from a view that sees the seam meridian (+x) and the north pole, shaded at every pixel (at
// coarser rates the uv jump at the seam rightly makes blocks there shade finer, which alone
// would change the picture).
Frame render_sphere(const testing::TempDir& tmp, const std::string& mesh,
                    std::vector<std::string> sets = {}) {
  const std::string scene =
      R"({"mesh": {"path": ")" + mesh + R"("}, "btf": {"offset": 0.03, "shading_rate": 1},
      "camera": {"azimuth_deg": 70, "elevation_deg": 35}, "image": {"width": 160, "height": 160}})";
  testing::write_text(tmp / "scene.json", scene);
  const Scene s(parse_scene(tmp / "scene.json", sets));
  CpuRenderer cpu(s);
  return cpu.render(s.camera());
}

struct Difference {
  float max = 0;
  size_t pixels = 0;  // pixels differing by more than 1/255 in some channel
};

Difference compare(const Image& a, const Image& b) {
  Difference d;
  EXPECT_EQ(a.data().size(), b.data().size());
  for (size_t i = 0; i < a.pixel_count(); ++i) {
    float m = 0;
    for (int c = 0; c < a.channels(); ++c) {
      const size_t k = i * size_t(a.channels()) + size_t(c);
      m = std::max(m, std::abs(a.data()[k] - b.data()[k]));
    }
    d.max = std::max(d.max, m);
    d.pixels += m > 1.0f / 255.0f;
  }
  return d;
}

}  // namespace

TEST(SeamRender, UvSphereMatchesTheSphereWithoutUvs) {
  testing::TempDir tmp;
  testing::write_text(tmp / "uv.obj", testing::uv_sphere_obj(16, 32, true));
  testing::write_text(tmp / "plain.obj", testing::uv_sphere_obj(16, 32, false));
  const Frame plain = render_sphere(tmp, "plain.obj");
  const Frame seamed = render_sphere(tmp, "uv.obj");
  double covered = 0;
  for (size_t i = 0; i < plain.surface.pixel_count(); ++i) covered += plain.surface.data()[i * 4 + 3];
  ASSERT_GT(covered, 0.2 * double(plain.surface.pixel_count()));
  // The same picture up to float rounding (the normals are sums of the same faces, in another
  // order): the seam is invisible and the offset surface has no crack along it.
  const Difference d = compare(seamed.final, plain.final);
  EXPECT_LT(d.max, 1e-4f);
  EXPECT_EQ(d.pixels, 0u);
  // The test sees seams: with every split kept (mesh.crease_deg 0, the old normals) the seam's
  // half fans shade the meridian and the poles visibly differently.
  const Difference split = compare(render_sphere(tmp, "uv.obj", {"mesh.crease_deg=0"}).final, plain.final);
  EXPECT_GT(split.max, 0.02f);
  EXPECT_GT(split.pixels, 50u);
}

}  // namespace pelt
