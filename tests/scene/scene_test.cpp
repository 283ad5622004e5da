// The built scene: every derived value is computed in one place, so an edit through a setter
// (the viewer's path) leaves the scene exactly as if it had been built with the edited value.
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

using namespace pelt;

namespace {

// The default scene, small, per image (which reads the tint tolerance), with an offset surface
// (so the surface, the body and the tolerance all depend on more than the size).
SceneDesc small_scene(std::vector<std::string> sets = {}) {
  for (const char* s : {"image.width=160", "image.height=120", "sampling.count=3000", "composite=per_image",
                        "btf.offset=0.01"})
    sets.push_back(s);
  return parse_scene(std::filesystem::path(PELT_SOURCE_DIR) / "examples/bunny_fur.json", sets);
}

void expect_same_camera(const Camera& a, const Camera& b, const char* what) {
  EXPECT_EQ(a.eye, b.eye) << what;
  EXPECT_EQ(a.near_plane, b.near_plane) << what;
  EXPECT_EQ(a.far_plane, b.far_plane) << what;
  EXPECT_EQ(a.view_proj, b.view_proj) << what;
}

void expect_same_derived(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.micropolygons().height, b.micropolygons().height);
  EXPECT_EQ(a.micropolygons().width, b.micropolygons().width);
  EXPECT_EQ(a.pattern().thresholds, b.pattern().thresholds);
  EXPECT_EQ(a.pattern().base_gray, b.pattern().base_gray);
  EXPECT_EQ(a.tint_depth_tolerance(), b.tint_depth_tolerance());
  EXPECT_EQ(a.camera_margin(), b.camera_margin());
  EXPECT_EQ(a.separate_prepass(), b.separate_prepass());
  EXPECT_EQ(a.body_geometry().positions, b.body_geometry().positions);
  EXPECT_EQ(a.surface_geometry().positions, b.surface_geometry().positions);
  EXPECT_EQ(a.body_geometry().x_axes, b.body_geometry().x_axes);
  expect_same_camera(a.camera(), b.camera(), "scene camera");
  expect_same_camera(a.orbit(40, 96, 96), b.orbit(40, 96, 96), "orbit");
}

}  // namespace

TEST(Scene, MovingTheSizeMovesEveryDerivedValue) {
  SceneDesc d = small_scene();
  d.micropolygons.prepass_inset = 0.5f;  // an inset prepass: the body then moves with the size
  const float size = 2.5f * d.micropolygons.size;
  Scene moved(d);
  const Scene before(d);
  const uint64_t geometry = moved.revisions().geometry;
  moved.set_micropolygon_size(size);  // what the viewer's size slider calls

  SceneDesc d2 = d;
  d2.micropolygons.size = size;
  const Scene fresh(d2);
  EXPECT_EQ(moved.desc().micropolygons.size, size);
  expect_same_derived(moved, fresh);
  EXPECT_GT(moved.revisions().geometry, geometry);  // backends holding meshes re-upload the body

  // And each of them did move (the test would pass on a scene that ignored the size otherwise).
  EXPECT_GT(moved.micropolygons().height, before.micropolygons().height);
  EXPECT_GT(moved.tint_depth_tolerance(), before.tint_depth_tolerance());
  EXPECT_NE(moved.body_geometry().positions, before.body_geometry().positions);
  EXPECT_NE(moved.camera().near_plane, before.camera().near_plane);

  // The frames agree bit for bit.
  CpuRenderer a(moved), b(fresh);
  const Frame fa = a.render(moved.camera()), fb = b.render(fresh.camera());
  EXPECT_GT(fa.micropolygons, 0u);
  EXPECT_EQ(fa.final.data(), fb.final.data());
  EXPECT_EQ(fa.pattern.data(), fb.pattern.data());
  EXPECT_EQ(fa.tints_computed_at_point, fb.tints_computed_at_point);
}

TEST(Scene, EveryEditEqualsABuiltScene) {
  const SceneDesc d = small_scene();
  Scene edited(d);
  CpuRenderer cpu(edited);
  (void)cpu.render(edited.camera());  // the renderer has seen the scene before it changes

  SceneDesc d2 = d;
  d2.pattern.thresholds = {0.3f, 0.7f};
  d2.composite = CompositeMode::PerPixel;
  d2.lights = {LightDesc{LightType::Directional, glm::normalize(Vec3(-0.5f, 0.4f, 0.6f))}};
  d2.sampling.count = 2000;
  d2.tilt.mode = TiltMode::Direction;
  d2.tilt.direction = Vec3(0, -1, 0);
  d2.tilt.elevation_deg = 50;
  edited.set_thresholds(d2.pattern.thresholds);
  edited.set_composite(d2.composite);
  edited.set_lights(d2.lights);
  edited.resample(d2.sampling, d2.tilt);
  const Scene fresh(d2);
  expect_same_derived(edited, fresh);
  EXPECT_EQ(edited.points().tilt, fresh.points().tilt);

  const Frame fa = cpu.render(edited.camera());
  CpuRenderer other(fresh);
  const Frame fb = other.render(fresh.camera());
  EXPECT_EQ(fa.final.data(), fb.final.data());
}

TEST(Scene, BackendsByName) {
  EXPECT_EQ(kBackendNames.find("cpu"), Backend::Cpu);
  EXPECT_EQ(kBackendNames.find("gl"), Backend::Gl);
  EXPECT_FALSE(kBackendNames.find("vulkan").has_value());
  EXPECT_EQ(kBackendNames.name(Backend::Gl), "gl");
  const Scene scene(small_scene({"composite=per_pixel"}));
  const auto r = make_frame_renderer(Backend::Cpu, scene);
  EXPECT_EQ(r->device(), "cpu");
  CpuRenderer direct(scene);
  EXPECT_EQ(r->render(scene.camera()).final.data(), direct.render(scene.camera()).final.data());
}
