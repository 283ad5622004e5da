// The viewer's light controls as state (viewer/light_panel.h): what each choice hands to
// Scene::set_lights, and that the scene takes it (the viewer's path, without a window).
#include <pelt/scene/scene.h>

#include <gtest/gtest.h>

#include "testing.h"
#include "viewer/light_panel.h"

namespace pelt::gl {
namespace {

SceneDesc scene_with_sky() {
  return parse_scene(std::filesystem::path(PELT_SOURCE_DIR) / "examples/bunny_fur.json",
                     {"image.width=64", "image.height=64", "sampling.count=500",
                      R"(lights=[{"type":"directional","direction":[0.3,0.6,0.75]},)"
                      R"({"type":"environment","zenith":[0.1,0.14,0.22],"rotation_deg":10,"intensity":2}])"});
}

size_t environments(const std::vector<LightDesc>& lights) {
  size_t n = 0;
  for (const LightDesc& l : lights) n += l.type == LightType::Environment;
  return n;
}

}  // namespace

TEST(ViewerLightPanel, EachEnvironmentChoice) {
  const SceneDesc d = scene_with_sky();
  const std::filesystem::path hdr = pelt::testing::data_dir() / "environments/sky_glow.hdr";
  LightPanel p(d, hdr, {});
  // Untouched: the scene's own lights.
  std::vector<LightDesc> l = p.lights();
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0].direction, d.lights[0].direction);
  EXPECT_EQ(l[1].environment, EnvironmentKind::Sky);
  EXPECT_EQ(l[1].rotation_deg, 10.0f);
  EXPECT_EQ(l[1].intensity, 2.0f);
  // Rotation and intensity turn and scale the scene's own entry.
  p.rotation_deg = 30, p.intensity = 0.5f;
  l = p.lights();
  EXPECT_EQ(l[1].rotation_deg, 40.0f);
  EXPECT_EQ(l[1].intensity, 1.0f);
  p.env = LightPanel::None;
  EXPECT_EQ(environments(p.lights()), 0u);
  p.env = LightPanel::Constant;
  l = p.lights();
  ASSERT_EQ(environments(l), 1u);
  EXPECT_EQ(l.back().environment, EnvironmentKind::Constant);
  EXPECT_EQ(l.back().intensity, 0.5f);
  p.env = LightPanel::Bundled;
  l = p.lights();
  EXPECT_EQ(l.back().environment, EnvironmentKind::Image);
  EXPECT_EQ(l.back().image, hdr);
  EXPECT_EQ(l.back().rotation_deg, 30.0f);
  // No image given: the file choice is unavailable and adds nothing.
  EXPECT_FALSE(p.available(LightPanel::File));
  p.env = LightPanel::File;
  EXPECT_EQ(environments(p.lights()), 0u);
  // The key light.
  p.set_key(90, 0);
  l = p.lights();
  EXPECT_NEAR(l[0].direction.x, 1.0f, 1e-6f);
  EXPECT_NEAR(l[0].direction.y, 0.0f, 1e-6f);
}

// The panel's path into the scene: each choice is a scene the setters accept, with the
// environment and the shadow maps the choice says.
TEST(ViewerLightPanel, SceneTakesEveryChoice) {
  const SceneDesc d = scene_with_sky();
  Scene scene(d);
  LightPanel p(d, pelt::testing::data_dir() / "environments/sky_glow.hdr", {});
  for (int choice = 0; choice < LightPanel::kEnvCount; ++choice) {
    if (!p.available(choice)) continue;
    p.env = choice;
    scene.set_lights(p.lights());
    EXPECT_EQ(scene.environment() != nullptr, choice != LightPanel::None) << LightPanel::kEnvNames[choice];
  }
  ASSERT_NE(scene.lights().at(0).shadow, nullptr);
  // The fur's opacity map, as its checkbox sets it.
  EXPECT_TRUE(p.fur_shadows);
  ASSERT_NE(scene.unit(), nullptr);
  EXPECT_NE(scene.lights().at(0).shadow->fur(), nullptr);
  p.fur_shadows = false;
  scene.set_fur_shadows(p.fur_shadows);
  EXPECT_EQ(scene.lights().at(0).shadow->fur(), nullptr);
  EXPECT_FALSE(scene.desc().shadows.fur);
  scene.set_fur_shadows(true);
  p.shadows = false;
  scene.set_shadows_enabled(p.shadows);
  EXPECT_EQ(scene.lights().at(0).shadow, nullptr);
  EXPECT_FALSE(scene.desc().shadows.enabled);
  // The bounce and the curved horizon, as the panel's checkboxes set them.
  EXPECT_TRUE(p.bounce && p.curved_horizon);
  EXPECT_FALSE(scene.bounce().empty());
  p.bounce = false, p.curved_horizon = false;
  scene.set_bounce_enabled(p.bounce);
  scene.set_curved_horizon(p.curved_horizon);
  EXPECT_TRUE(scene.bounce().empty());
  EXPECT_FALSE(scene.desc().btf.curved_horizon);
  scene.set_bounce_enabled(true);
  scene.set_curved_horizon(true);
  // Moving the key light gives it a map made for its new direction.
  scene.set_shadows_enabled(true);
  p.set_key(-60, 20);
  scene.set_lights(p.lights());
  ASSERT_NE(scene.lights().at(0).shadow, nullptr);
  EXPECT_TRUE(scene.lights().at(0).shadow->made_for(scene.lights().at(0)));
}

}  // namespace pelt::gl
