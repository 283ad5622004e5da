// The GL backend behind the frame-renderer interface: chosen by name, and following edits made
// to the Scene (the viewer's path) exactly as a GL renderer of a freshly built scene would draw.
#include <pelt/gl/gl_frame_renderer.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>

#include "gl_testing.h"

#include <filesystem>

using namespace pelt;

namespace {

SceneDesc small_scene() {
  return parse_scene(std::filesystem::path(PELT_SOURCE_DIR) / "examples/bunny_fur.json",
                     {"image.width=128", "image.height=96", "sampling.count=3000", "composite=per_image"});
}

}  // namespace

TEST(GlFrameRenderer, FollowsTheScenesEdits) {
  PELT_REQUIRE_GL();
  const SceneDesc d = small_scene();
  Scene edited(d);
  gl::GlFrameRenderer gl(edited, gl::GlFrameRenderer::CurrentContext{});
  const Frame first = gl.render(edited.camera());
  edited.set_micropolygon_size(2 * d.micropolygons.size);
  edited.set_thresholds({0.35f, 0.65f});
  SamplingDesc sd = d.sampling;
  sd.count = 2500;
  edited.resample(sd, d.tilt);
  const Frame after = gl.render(edited.camera());

  SceneDesc d2 = d;
  d2.micropolygons.size = 2 * d.micropolygons.size;
  d2.pattern.thresholds = {0.35f, 0.65f};
  d2.sampling = sd;
  const Scene fresh(d2);
  gl::GlFrameRenderer other(fresh, gl::GlFrameRenderer::CurrentContext{});
  const Frame expected = other.render(fresh.camera());
  EXPECT_NE(first.final.data(), after.final.data());
  EXPECT_EQ(after.final.data(), expected.final.data());
  EXPECT_EQ(after.micropolygons, expected.micropolygons);
}

TEST(GlFrameRenderer, ChosenByName) {
  PELT_REQUIRE_GL();
  const Scene scene(small_scene());
  const auto r = make_frame_renderer(Backend::Gl, scene);  // its own headless context
  EXPECT_NE(r->device(), "cpu");
  EXPECT_GT(r->render(scene.camera()).micropolygons, 0u);
}
